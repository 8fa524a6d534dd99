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

void CorrespondenceStats::Add(const CorrespondenceStats& other) {
  num_pairs += other.num_pairs;
  num_accepted += other.num_accepted;
  num_removed_by_residual += other.num_removed_by_residual;
  counts.raw += other.counts.raw;
  counts.kabsch += other.counts.kabsch;
  counts.degenerate += other.counts.degenerate;
  counts.surface_area += other.counts.surface_area;
  counts.dense_verify += other.counts.dense_verify;
  for (const auto& [stage, n] : other.rejected_at) rejected_at[stage] += n;
}

}  // namespace bundle
