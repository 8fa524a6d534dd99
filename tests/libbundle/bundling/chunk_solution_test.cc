// ChunkSummary::solution and message say what the chunk's poses are: the
// local solve's ("optimised"), the chained Kabsch poses when the solve gave
// no usable solution or had nothing to solve ("kabsch"), or none ("failed").
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "libbundle/bundling/bundler.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "tests/testing/bundling.h"

namespace bundle {
namespace {

// One chunk of a noise-free synthetic sweep at 320x240.
std::unique_ptr<SyntheticSequence> MakeSequence(int num_frames) {
  return testing::SmallSyntheticSequence(num_frames);
}

// The chunk's poses are the output: one chunk (one keyframe, so no global
// solve) and no refinement.
BundlingOptions TestOptions() {
  BundlingOptions options = testing::SmallBundlingOptions();
  options.refine.enabled = false;
  options.num_threads = 1;
  return options;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

using testing::AteRmse;

// A dense depth weight this large overflows the normal equations (or the
// cost and gradient): the solver reports a failure. It is a valid
// configuration, and the way a diverging solve looks to the bundler.
constexpr double kOverflowingWeight = 1e308;

TEST(ChunkSolution, FailedLocalSolveKeepsTheChainedKabschPoses) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(11);

  // Reference: the local solve succeeds.
  StatusOr<BundlingResult> solved =
      RunBundling(*sequence, TestOptions(), {0, false});
  ASSERT_TRUE(solved.ok()) << solved.status().message();
  ASSERT_EQ(solved->chunks.size(), 1u);
  EXPECT_EQ(solved->chunks[0].solution, "optimised")
      << solved->chunks[0].message;
  EXPECT_EQ(solved->chunks[0].message, "");

  // The first GN step (depth weight 1) moves the poses, the second one fails:
  // the chunk must not keep the half-solved poses either.
  BundlingOptions late = TestOptions();
  late.local.depth_weight_schedule = {1.0, kOverflowingWeight};
  StatusOr<BundlingResult> late_fail = RunBundling(*sequence, late, {0, false});
  ASSERT_TRUE(late_fail.ok()) << late_fail.status().message();
  const ChunkSummary& chunk = late_fail->chunks[0];
  ASSERT_EQ(chunk.solves.size(), 2u);
  EXPECT_TRUE(chunk.solves[0].IsSolutionUsable()) << chunk.solves[0].message;
  EXPECT_GT(chunk.solves[0].iterations, 0);
  ASSERT_FALSE(chunk.solves[1].IsSolutionUsable()) << chunk.solves[1].message;
  EXPECT_EQ(chunk.solution, "kabsch") << chunk.message;
  EXPECT_TRUE(Contains(chunk.message, "local solve 2 (gauss_newton/pcg)"))
      << chunk.message;
  EXPECT_TRUE(Contains(chunk.message, chunk.solves[1].message))
      << chunk.message;
  EXPECT_TRUE(Contains(chunk.message, "using the chained Kabsch poses"))
      << chunk.message;
  EXPECT_EQ(chunk.num_valid_frames, 11);
  EXPECT_EQ(late_fail->num_invalid_frames, 0);

  // Every solve fails: the same chained poses, to the bit.
  BundlingOptions all = TestOptions();
  all.local.terms.sparse_weight = kOverflowingWeight;
  all.local.terms.depth_weight = kOverflowingWeight;
  StatusOr<BundlingResult> all_fail = RunBundling(*sequence, all, {0, false});
  ASSERT_TRUE(all_fail.ok()) << all_fail.status().message();
  ASSERT_EQ(all_fail->chunks[0].solves.size(), 1u);
  EXPECT_FALSE(all_fail->chunks[0].solves[0].IsSolutionUsable());
  EXPECT_EQ(all_fail->chunks[0].solution, "kabsch");
  EXPECT_TRUE(Contains(all_fail->chunks[0].message, "local solve 1 "))
      << all_fail->chunks[0].message;

  bool differs_from_solved = false;
  for (int i = 0; i < 11; ++i) {
    ASSERT_TRUE(late_fail->frames[i].valid) << late_fail->frames[i].reason;
    ASSERT_TRUE(all_fail->frames[i].valid) << all_fail->frames[i].reason;
    double a[7], b[7], c[7];
    late_fail->frames[i].world_from_cam.ToParameters(a);
    all_fail->frames[i].world_from_cam.ToParameters(b);
    solved->frames[i].world_from_cam.ToParameters(c);
    for (int k = 0; k < 7; ++k) {
      EXPECT_EQ(a[k], b[k]) << "frame " << i;
      differs_from_solved |= a[k] != c[k];
    }
  }
  EXPECT_TRUE(differs_from_solved);
  // The chained poses are a usable fallback on clean data.
  const double ate_kabsch = AteRmse(*sequence, *late_fail);
  const double ate_solved = AteRmse(*sequence, *solved);
  std::cout << "ATE optimised " << ate_solved * 1000.0 << " mm, chained Kabsch "
            << ate_kabsch * 1000.0 << " mm\n";
  EXPECT_LT(ate_kabsch, 0.01);
}

TEST(ChunkSolution, ChunkWithOneFramePlacedIsNotOptimised) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(11);
  const testing::EditedReader reader =
      testing::BlankDepth(sequence.get(), 1, 10);
  StatusOr<BundlingResult> result =
      RunBundling(reader, TestOptions(), {0, false});
  ASSERT_TRUE(result.ok()) << result.status().message();
  const ChunkSummary& chunk = result->chunks[0];
  EXPECT_EQ(chunk.solution, "kabsch") << chunk.message;
  EXPECT_TRUE(chunk.solves.empty());
  EXPECT_EQ(chunk.message,
            "no local solve: frame 0 is the only frame of the chunk placed");
  EXPECT_EQ(chunk.num_valid_frames, 1);
  EXPECT_TRUE(result->frames[0].valid);
  for (int i = 1; i < 11; ++i) {
    EXPECT_FALSE(result->frames[i].valid) << i;
    EXPECT_TRUE(Contains(result->frames[i].reason, "no usable depth"))
        << result->frames[i].reason;
  }
}

TEST(ChunkSolution, ChunkWithoutPlacedFrameFails) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(11);
  const testing::EditedReader reader =
      testing::BlankDepth(sequence.get(), 0, 10);
  StatusOr<BundlingResult> result =
      RunBundling(reader, TestOptions(), {0, false});
  ASSERT_TRUE(result.ok()) << result.status().message();
  const ChunkSummary& chunk = result->chunks[0];
  EXPECT_EQ(chunk.solution, "failed");
  EXPECT_EQ(chunk.message, "no frame of the chunk could be placed");
  EXPECT_EQ(chunk.keyframe, -1);
  EXPECT_EQ(result->num_invalid_frames, 11);
}

}  // namespace
}  // namespace bundle
