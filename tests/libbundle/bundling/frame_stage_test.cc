#include "libbundle/bundling/frame_stage.h"

#include <memory>

#include <gtest/gtest.h>

#include "tests/testing/bundling.h"

namespace bundle {
namespace {

TEST(FrameStage, GivesKeypointsAndDenseCacheOfASyntheticFrame) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(3);
  const BundlingOptions options = testing::SmallBundlingOptions();
  const StageFrame frame = FrameStage(*sequence, options).Run(1);
  EXPECT_TRUE(frame.usable) << frame.reason;
  EXPECT_TRUE(frame.has_depth);
  EXPECT_TRUE(frame.reason.empty());
  EXPECT_EQ(frame.frame.id, 1);
  EXPECT_GE(static_cast<int>(frame.frame.keypoints.size()),
            options.min_frame_keypoints);
  EXPECT_LE(static_cast<int>(frame.frame.keypoints.size()),
            options.front_end.features.max_num_features);
  EXPECT_EQ(frame.frame.descriptors.rows,
            static_cast<int>(frame.frame.keypoints.size()));
  EXPECT_EQ(frame.frame.dense.width, 80);
  EXPECT_EQ(frame.frame.dense.height, 60);
  for (const Keypoint& k : frame.frame.keypoints) {
    ASSERT_GT(k.point_in_cam.z(), 0.0);
  }
}

TEST(FrameStage, SaysWhyAFrameIsNotUsable) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(3);
  const BundlingOptions options = testing::SmallBundlingOptions();
  const testing::EditedReader no_depth = testing::BlankDepth(&*sequence, 0, 0);
  const StageFrame blank = FrameStage(no_depth, options).Run(0);
  EXPECT_FALSE(blank.usable);
  EXPECT_FALSE(blank.has_depth);
  EXPECT_NE(blank.reason.find("no usable depth"), std::string::npos)
      << blank.reason;

  const testing::EditedReader grey = testing::BlankColor(&*sequence, 0, 0);
  const StageFrame wall = FrameStage(grey, options).Run(0);
  EXPECT_FALSE(wall.usable);
  EXPECT_TRUE(wall.has_depth);  // ICP can still place it
  EXPECT_NE(wall.reason.find("too few features"), std::string::npos)
      << wall.reason;
}

TEST(FrameStage, RangeEqualsFrameByFrameForAnyThreadCount) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(4);
  const BundlingOptions options = testing::SmallBundlingOptions();
  const FrameStage stage(*sequence, options);
  const std::vector<StageFrame> range = stage.RunRange(1, 3, 2);
  ASSERT_EQ(range.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const StageFrame one = stage.Run(1 + k);
    EXPECT_EQ(range[k].frame.id, 1 + k);
    ASSERT_EQ(range[k].frame.keypoints.size(), one.frame.keypoints.size());
    for (size_t p = 0; p < one.frame.keypoints.size(); ++p) {
      EXPECT_EQ(range[k].frame.keypoints[p].point_in_cam,
                one.frame.keypoints[p].point_in_cam);
    }
    EXPECT_EQ(range[k].frame.dense.depth, one.frame.dense.depth);
  }
}

}  // namespace
}  // namespace bundle
