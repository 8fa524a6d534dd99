#include "libbundle/bundling/global_stage.h"

#include <memory>

#include <gtest/gtest.h>

#include "tests/testing/bundling.h"

namespace bundle {
namespace {

Pose3d At(double x) {
  Pose3d pose = Pose3d::Identity();
  pose.translation() = Vector3d(x, 0.0, 0.0);
  return pose;
}

TEST(GlobalCandidates, KeepsThePreviousAndTheNearestByPredictedPose) {
  const std::vector<int> matchable = {0, 1, 2, 3, 4};
  const std::vector<std::optional<Pose3d>> priors = {At(0), At(1), At(2),
                                                     std::nullopt, At(4)};
  EXPECT_EQ(GlobalCandidates(matchable, priors, At(0.1), 4, 2, 30.0),
            (std::vector<int>{0, 4}));
  EXPECT_EQ(GlobalCandidates(matchable, priors, At(2.2), 4, 3, 30.0),
            (std::vector<int>{1, 2, 4}));
  // No prediction, no limit or few keyframes: all of them.
  EXPECT_EQ(GlobalCandidates(matchable, priors, std::nullopt, 4, 2, 30.0),
            matchable);
  EXPECT_EQ(GlobalCandidates(matchable, priors, At(0.1), 4, 0, 30.0),
            matchable);
  EXPECT_EQ(GlobalCandidates(matchable, priors, At(0.1), 4, 5, 30.0),
            matchable);
}

TEST(GlobalStage, SolvesTheKeyframesOfThreeChunks) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(31);
  const BundlingOptions options = testing::SmallBundlingOptions();
  std::vector<ChunkResult> chunks =
      testing::SolveChunksAlone(*sequence, options);
  ASSERT_EQ(chunks.size(), 3u);
  const std::vector<Frame> keyframes = TakeKeyframes(&chunks);
  ASSERT_EQ(keyframes.size(), 3u);
  EXPECT_TRUE(chunks[0].keyframe.keypoints.empty());  // moved out
  const StatusOr<GlobalResult> global =
      GlobalStage(options, 2).Run(chunks, keyframes);
  ASSERT_TRUE(global.ok()) << global.status().message();
  EXPECT_EQ(global->keyframe_frame, (std::vector<int>{0, 10, 20}));
  EXPECT_EQ(global->keyframe_chunk, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(global->keyframe_ok, (std::vector<bool>{true, true, true}));
  EXPECT_EQ(global->problem_frames, (std::vector<int>{0, 10, 20}));
  ASSERT_EQ(global->problem.NumPoses(), 3);
  EXPECT_FALSE(global->summary.solves.empty());
  EXPECT_GE(global->summary.correspondences.num_accepted, 2);
  EXPECT_EQ(global->pairs.size(),
            static_cast<size_t>(global->summary.correspondences.num_accepted));
  const Pose3d gt_world_from_0 = *sequence->Frame(0).world_from_cam_gt;
  for (int kf = 0; kf < 3; ++kf) {
    const Pose3d gt =
        gt_world_from_0.Inverse() * *sequence->Frame(10 * kf).world_from_cam_gt;
    EXPECT_LT(
        (gt.translation() - global->problem.pose(kf).translation()).norm(),
        0.005)
        << kf;
  }
}

}  // namespace
}  // namespace bundle
