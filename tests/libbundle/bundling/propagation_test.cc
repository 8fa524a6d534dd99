#include "libbundle/bundling/propagation.h"

#include <gtest/gtest.h>

namespace bundle {
namespace {

Pose3d Moved(double x, double angle) {
  return Pose3d(Eigen::Quaterniond(Eigen::AngleAxisd(angle, Vector3d::UnitY())),
                Vector3d(x, 0.1, 0.0));
}

void ExpectSame(const Pose3d& a, const Pose3d& b) {
  EXPECT_LT((a.translation() - b.translation()).norm(), 1e-12);
  EXPECT_LT(RotationAngle(a.Inverse() * b), 1e-12);
}

ChunkResult Chunk(int first, std::vector<std::optional<Pose3d>> poses,
                  int anchor) {
  ChunkResult chunk;
  chunk.first_frame = first;
  chunk.num_frames = static_cast<int>(poses.size());
  chunk.anchor = anchor;
  chunk.anchor_from_cam = std::move(poses);
  return chunk;
}

TEST(PropagatePoses, ComposesKeyframePosesWithLocalPoses) {
  const Pose3d t1 = Moved(0.1, 0.01), t2 = Moved(0.2, 0.02);
  const Pose3d t3 = Moved(0.3, -0.01);
  std::vector<ChunkResult> chunks = {
      Chunk(0, {Pose3d::Identity(), t1, t2}, 0),
      Chunk(2, {Pose3d::Identity(), t3, std::nullopt}, 0),
      Chunk(4, {std::nullopt, std::nullopt}, -1)};
  GlobalResult global;
  const Pose3d g0 = Moved(1.0, 0.5), g1 = Moved(1.2, 0.52);
  global.problem = BundleProblem({g0, g1});
  global.keyframe_to_problem = {0, 1};
  global.keyframe_ok = {true, true};
  global.keyframe_why = {"", ""};
  std::vector<FrameResult> frames(6);
  const std::vector<std::optional<Pose3d>> poses =
      PropagatePoses(chunks, global, &frames);
  ASSERT_EQ(poses.size(), 6u);
  ExpectSame(*poses[0], g0);
  ExpectSame(*poses[1], g0 * t1);
  ExpectSame(*poses[2], g1);  // the later chunk's
  EXPECT_EQ(frames[2].chunk, 1);
  ExpectSame(*poses[3], g1 * t3);
  EXPECT_FALSE(poses[4].has_value());
  EXPECT_EQ(frames[4].reason, "chunk 2 has no valid frame");
  EXPECT_EQ(frames[5].reason, "chunk 2 has no valid frame");
}

TEST(PropagatePoses, AKeyframeWithoutGlobalPoseLeavesItsChunkOut) {
  std::vector<ChunkResult> chunks = {
      Chunk(0, {Pose3d::Identity(), Moved(0.1, 0.0)}, 0),
      Chunk(1, {Pose3d::Identity(), Moved(0.1, 0.0)}, 0)};
  GlobalResult global;
  global.problem = BundleProblem({Pose3d::Identity()});
  global.keyframe_to_problem = {0, -1};
  global.keyframe_ok = {true, false};
  global.keyframe_why = {"", "keyframe 1 has no valid link"};
  std::vector<FrameResult> frames(3);
  const std::vector<std::optional<Pose3d>> poses =
      PropagatePoses(chunks, global, &frames);
  EXPECT_TRUE(poses[1].has_value());  // placed by chunk 0
  EXPECT_TRUE(frames[1].reason.empty());
  EXPECT_FALSE(poses[2].has_value());
  EXPECT_EQ(frames[2].reason, "keyframe 1 has no valid link");
}

}  // namespace
}  // namespace bundle
