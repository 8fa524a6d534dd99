// A bundling from chunk results computed in pieces (shards written to bytes
// and read back) is bit-identical to the one-process RunBundling.
#include <memory>

#include <gtest/gtest.h>

#include "libbundle/bundling/bundler.h"
#include "libbundle/bundling/chunk_shard.h"
#include "tests/testing/bundling.h"

namespace bundle {
namespace {

using testing::BundleFromShards;

// Three shards of one chunk each: two shard boundaries, each with an overlap
// frame that both neighbouring shards hold (two shards test a subset of it).
TEST(ShardedBundling, ThreeShardsEqualTheOneProcessRun) {
  // Depth late by the synthetic default, so the overlap frames go through
  // depth-time compensation in each chunk; one frame without texture.
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(31, /*noise=*/true);
  const testing::EditedReader reader = testing::BlankColor(&*sequence, 14, 14);
  const BundlingOptions options = testing::SmallBundlingOptions();
  const StatusOr<BundlingResult> one = RunBundling(reader, options, {0, false});
  ASSERT_TRUE(one.ok()) << one.status().message();
  ASSERT_EQ(one->chunks.size(), 3u);
  const StatusOr<BundlingResult> three =
      BundleFromShards(reader, options, {{0, 1}, {1, 2}, {2, 3}});
  ASSERT_TRUE(three.ok()) << three.status().message();
  testing::ExpectSameBundling(*one, *three);
}

TEST(ShardedBundling, ChunksThatDoNotMatchThePlanAreRefused) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(21);
  const BundlingOptions options = testing::SmallBundlingOptions();
  StatusOr<std::vector<ChunkResult>> chunks =
      RunChunkStages(*sequence, options, 21, 0, 2, {0, false});
  ASSERT_TRUE(chunks.ok());
  std::vector<ChunkResult> one_missing;
  one_missing.push_back((*chunks)[0]);
  const StatusOr<BundlingResult> missing =
      BundleChunks(*sequence, options, 21, std::move(one_missing));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kInvalidArgument);
  // A plan of 31 frames has 3 chunks.
  EXPECT_FALSE(BundleChunks(*sequence, options, 31, *chunks).ok());
  EXPECT_FALSE(RunChunkStages(*sequence, options, 21, 1, 3, {0, false}).ok());
}

}  // namespace
}  // namespace bundle
