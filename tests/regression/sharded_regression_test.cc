// A sharded bundling of ../shared/data/tum_fr1_xyz_300 (three shards through
// the shard format) is bit-identical to the one-process run; skipped when
// the data is absent.
#include <gtest/gtest.h>

#include "libbundle/bundling/bundler.h"
#include "libbundle/io/sequence.h"
#include "tests/testing/bundling.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

TEST(ShardedRegression, TumFr1Xyz300ThreeShardsEqualOneProcess) {
  const std::string path = testing::SharedDataPath("tum_fr1_xyz_300");
  if (path.empty()) GTEST_SKIP() << "tum_fr1_xyz_300 not in shared data";
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(path, SequenceOptions());
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  const BundlingOptions options;  // the defaults of RunBundling
  const StatusOr<BundlingResult> one =
      RunBundling(**reader, options, {0, false});
  ASSERT_TRUE(one.ok()) << one.status().message();
  const int num_chunks = static_cast<int>(one->chunks.size());
  ASSERT_GE(num_chunks, 3);
  const StatusOr<BundlingResult> sharded =
      testing::BundleFromShards(**reader, options,
                                {{0, num_chunks / 3},
                                 {num_chunks / 3, 2 * num_chunks / 3},
                                 {2 * num_chunks / 3, num_chunks}});
  ASSERT_TRUE(sharded.ok()) << sharded.status().message();
  testing::ExpectSameBundling(*one, *sharded);
}

}  // namespace
}  // namespace bundle
