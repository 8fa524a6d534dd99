#include "libbundle/bundling/bundling_summary.h"

namespace bundle {

void CorrespondenceStats::Add(const PairCorrespondences& pair) {
  ++num_pairs;
  if (pair.accepted) ++num_accepted;
  counts.raw += pair.counts.raw;
  counts.kabsch += pair.counts.kabsch;
  counts.degenerate += pair.counts.degenerate;
  counts.surface_area += pair.counts.surface_area;
  counts.dense_verify += pair.counts.dense_verify;
  if (!pair.accepted) ++rejected_at[FilterStageName(pair.stage)];
}

}  // namespace bundle
