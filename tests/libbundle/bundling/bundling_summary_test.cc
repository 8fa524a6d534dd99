// libbundle/bundling/bundling_summary: CorrespondenceStats sums pairs, and
// sets of them, the same way.
#include "libbundle/bundling/bundling_summary.h"

#include <gtest/gtest.h>

namespace bundle {
namespace {

PairCorrespondences Pair(bool accepted, FilterStage stage, int raw) {
  PairCorrespondences pair;
  pair.accepted = accepted;
  pair.stage = stage;
  pair.counts.raw = raw;
  pair.counts.kabsch = accepted ? raw - 1 : 0;
  pair.counts.dense_verify = accepted ? raw - 2 : 0;
  return pair;
}

TEST(CorrespondenceStats, AddingSetsEqualsAddingTheirPairs) {
  const PairCorrespondences pairs[] = {Pair(true, FilterStage::kAccepted, 10),
                                       Pair(false, FilterStage::kKabsch, 7),
                                       Pair(false, FilterStage::kMatching, 2),
                                       Pair(false, FilterStage::kKabsch, 4)};
  CorrespondenceStats all;
  CorrespondenceStats first;
  CorrespondenceStats second;
  for (int i = 0; i < 4; ++i) {
    all.Add(pairs[i]);
    (i < 2 ? first : second).Add(pairs[i]);
  }
  first.num_removed_by_residual = 1;
  all.num_removed_by_residual = 1;
  CorrespondenceStats merged;
  merged.Add(first);
  merged.Add(second);
  EXPECT_EQ(merged.num_pairs, 4);
  EXPECT_EQ(merged.num_pairs, all.num_pairs);
  EXPECT_EQ(merged.num_accepted, all.num_accepted);
  EXPECT_EQ(merged.num_removed_by_residual, 1);
  EXPECT_EQ(merged.counts.raw, all.counts.raw);
  EXPECT_EQ(merged.counts.kabsch, all.counts.kabsch);
  EXPECT_EQ(merged.counts.dense_verify, all.counts.dense_verify);
  EXPECT_EQ(merged.rejected_at, all.rejected_at);
  EXPECT_EQ(merged.rejected_at.at(FilterStageName(FilterStage::kKabsch)), 2);
}

}  // namespace
}  // namespace bundle
