#include "libbundle/tracking/tracker.h"

#include <algorithm>
#include <iostream>
#include <memory>

#include <gtest/gtest.h>

#include "tests/testing/heightfield_scene.h"
#include "tests/testing/synthetic.h"

namespace bundle {
namespace {

// Largest position error of the tracked poses against the depth camera's
// ground truth, both relative to frame 0.
double TrackSequence(const SyntheticSequence& sequence,
                     const TrackerOptions& options, int* num_lost) {
  const Pose3d gt0 = sequence.WorldFromDepthCam(0);
  Tracker tracker(options, sequence.depth_camera());
  double max_error = 0;
  *num_lost = 0;
  for (int i = 0; i < sequence.NumFrames(); ++i) {
    const RgbdFrame frame = testing::ReadFrameOrDie(sequence, i);
    const StatusOr<TrackedFrame> tracked =
        tracker.Track(frame.depth, frame.color);
    EXPECT_TRUE(tracked.ok()) << tracked.status().ToString();
    if (!tracked->valid) {
      ++*num_lost;
      continue;
    }
    const Pose3d gt = gt0.Inverse() * sequence.WorldFromDepthCam(i);
    max_error = std::max(
        max_error,
        (tracked->world_from_cam.translation() - gt.translation()).norm());
  }
  return max_error;
}

TrackerOptions FastOptions(TrackingMode mode) {
  TrackerOptions options;
  options.mode = mode;
  options.tsdf.voxel_size = 0.02;
  return options;
}

TEST(Tracker, FollowsSyntheticLoopFrameToFrameAndToModel) {
  // 160x120 room loop, exact depth: 24 frames of a 20 s turn (about 1.2 deg
  // per frame).
  SyntheticSequenceOptions synth =
      testing::SyntheticTestOptions(24, 160, false);
  synth.trajectory.duration_s = 20.0;
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::MakeSyntheticSequence(synth);
  for (TrackingMode mode :
       {TrackingMode::kFrameToFrame, TrackingMode::kFrameToModel}) {
    int lost = 0;
    const double error = TrackSequence(*sequence, FastOptions(mode), &lost);
    std::cout << TrackingModeName(mode) << ": max error " << error * 1000
              << " mm, lost " << lost << "\n";
    EXPECT_EQ(lost, 0) << TrackingModeName(mode);
    EXPECT_LT(error, mode == TrackingMode::kFrameToFrame ? 0.01 : 0.02)
        << TrackingModeName(mode);
  }
}

TEST(Tracker, LosesFrameWithoutDepthAndRecovers) {
  const CameraIntrinsics camera = testing::TestCamera(160, 120);
  const testing::HeightField scene = testing::BumpyScene();
  TrackerOptions options = FastOptions(TrackingMode::kFrameToModel);
  options.tsdf.voxel_size = 0.01;
  Tracker tracker(options, camera);
  cv::Mat depth, color;
  testing::RenderHeightField(scene, camera, Pose3d(), &depth, &color);
  StatusOr<TrackedFrame> first = tracker.Track(depth, color);
  ASSERT_TRUE(first.ok());
  EXPECT_TRUE(first->valid);
  EXPECT_TRUE(first->first);
  // No depth at all: lost, with a message.
  StatusOr<TrackedFrame> empty = tracker.Track(
      cv::Mat::zeros(camera.height, camera.width, CV_32FC1), color);
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(empty->valid);
  EXPECT_NE(empty->message.find("frame 1"), std::string::npos)
      << empty->message;
  // The next frame tracks against the last good pose again.
  const Pose3d moved(Eigen::Quaterniond::Identity(), Vector3d(0.01, 0, 0));
  testing::RenderHeightField(scene, camera, moved, &depth, &color);
  StatusOr<TrackedFrame> next = tracker.Track(depth, color);
  ASSERT_TRUE(next.ok());
  EXPECT_TRUE(next->valid) << next->message;
  EXPECT_LT((next->world_from_cam.translation() - moved.translation()).norm(),
            2e-3);
  // Wrong sizes are errors, not lost frames.
  EXPECT_FALSE(tracker.Track(cv::Mat(10, 10, CV_32FC1), cv::Mat()).ok());
}

TEST(Tracker, StopsAfterMaxConsecutiveLostAndCountsResetOnSuccess) {
  const CameraIntrinsics camera = testing::TestCamera(160, 120);
  const testing::HeightField scene = testing::BumpyScene();
  TrackerOptions options = FastOptions(TrackingMode::kFrameToModel);
  options.max_consecutive_lost = 3;
  Tracker tracker(options, camera);
  cv::Mat depth, color;
  testing::RenderHeightField(scene, camera, Pose3d(), &depth, &color);
  ASSERT_TRUE(tracker.Track(depth, color).ok());
  const cv::Mat no_depth =
      cv::Mat::zeros(camera.height, camera.width, CV_32FC1);
  auto lose = [&](int expected_count, bool expected_stop) {
    StatusOr<TrackedFrame> lost = tracker.Track(no_depth, color);
    ASSERT_TRUE(lost.ok());
    EXPECT_FALSE(lost->valid);
    EXPECT_EQ(lost->consecutive_lost, expected_count);
    EXPECT_EQ(lost->stop, expected_stop) << lost->message;
    if (expected_stop) {
      EXPECT_NE(lost->message.find("3 frames lost in a row "
                                   "(tracking.max_consecutive_lost = 3)"),
                std::string::npos)
          << lost->message;
    }
  };
  lose(1, false);
  lose(2, false);
  StatusOr<TrackedFrame> good = tracker.Track(depth, color);
  ASSERT_TRUE(good.ok());
  EXPECT_TRUE(good->valid) << good->message;
  EXPECT_EQ(good->consecutive_lost, 0);
  lose(1, false);
  lose(2, false);
  lose(3, true);
  // 0 never stops.
  options.max_consecutive_lost = 0;
  Tracker patient(options, camera);
  ASSERT_TRUE(patient.Track(depth, color).ok());
  for (int i = 0; i < 5; ++i) {
    StatusOr<TrackedFrame> lost = patient.Track(no_depth, color);
    ASSERT_TRUE(lost.ok());
    EXPECT_FALSE(lost->stop);
    EXPECT_EQ(lost->consecutive_lost, i + 1);
  }
}

TEST(Tracker, ValidateNamesTheKey) {
  TrackerOptions options;
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;
  options.icp.max_distance = 0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "tracking.icp.max_distance = 0; must be > 0");
  options = TrackerOptions();
  options.icp.iterations_per_level = {10, 5};
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error,
            "tracking.icp.iterations_per_level.size() = 2; must equal "
            "num_levels = 3");
  options = TrackerOptions();
  options.depth.bilateral_radius = 40;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "tracking.depth.bilateral_radius = 40; must be in [1, 32]");
  options = TrackerOptions();
  options.max_translation = -1;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "tracking.max_translation = -1; must be > 0");
  options = TrackerOptions();
  options.max_consecutive_lost = -1;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error,
            "tracking.max_consecutive_lost = -1; must be >= 0 (0 = never "
            "stop)");
  options = TrackerOptions();
  options.raycast.min_weight = 0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("tracking.raycast.min_weight", 0), 0u) << error;
  TrackingMode mode;
  EXPECT_TRUE(TrackingModeFromString("frame_to_model", &mode));
  EXPECT_EQ(mode, TrackingMode::kFrameToModel);
  EXPECT_FALSE(TrackingModeFromString("model", &mode));
}

}  // namespace
}  // namespace bundle
