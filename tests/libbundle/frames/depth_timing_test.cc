// Depth/colour time offset compensation (libbundle/frames/depth_timing.h):
// exact on constant-velocity motion and planes, and on the synthetic
// sequence (depth rendered 15 ms after colour, ground truth exact) the lifted
// keypoints and the dense cache come much closer to what the colour-time
// camera sees.
#include "libbundle/frames/depth_timing.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "libbundle/features/feature_extractor.h"
#include "libbundle/frames/frame.h"
#include "tests/testing/synthetic.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::nth_element(values.begin(), values.begin() + values.size() / 2,
                   values.end());
  return values[values.size() / 2];
}

// A camera moving at constant body velocity xi (per second) from `start`.
Pose3d ConstantVelocity(const Pose3d& start, const Vector6d& xi, double t) {
  return start * Pose3d::Exp(xi * t);
}

TEST(DepthTiming, ConstantVelocityIsExact) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose3d start = testing::RandomPose(&rng, M_PI, 2.0);
    Vector6d xi;
    xi << testing::RandomVector(&rng, 1.0), testing::RandomVector(&rng, 0.5);
    const double ta = 0.1, tb = 0.2, tc = 0.15, td = 0.137;
    const Pose3d color_from_depth_true =
        ConstantVelocity(start, xi, tc).Inverse() *
        ConstantVelocity(start, xi, td);
    const Pose3d estimate =
        ColorFromDepthCamera(ConstantVelocity(start, xi, ta).Inverse() *
                                 ConstantVelocity(start, xi, tb),
                             tb - ta, td - tc);
    const Pose3d error = color_from_depth_true.Inverse() * estimate;
    EXPECT_LT(error.translation().norm(), 1e-12);
    EXPECT_LT(RotationAngle(error), 1e-12);
  }
}

TEST(DepthTiming, EstimateUsesNeighboursAndSkipsWhatItCannotDo) {
  const Pose3d start = Pose3d::Identity();
  Vector6d xi;
  xi << 0.2, -0.1, 0.3, 0.35, 0.05, -0.1;
  std::vector<Frame> frames(5);
  std::vector<std::optional<Pose3d>> poses(5);
  for (int k = 0; k < 5; ++k) {
    frames[k].timestamp = k / 30.0;
    frames[k].depth_timestamp = frames[k].timestamp + (k % 2 ? 0.012 : -0.009);
    poses[k] = ConstantVelocity(start, xi, frames[k].timestamp);
  }
  frames[3].depth_timestamp = frames[3].timestamp + 0.2;  // > max_offset_s
  frames[4].depth_timestamp = frames[4].timestamp;        // nothing to do
  poses[2].reset();                                       // no pose
  std::vector<const Frame*> pointers;
  for (const Frame& f : frames) pointers.push_back(&f);
  DepthTimingOptions options;
  const std::vector<std::optional<Pose3d>> estimates =
      EstimateColorFromDepth(pointers, poses, options);
  ASSERT_EQ(estimates.size(), 5u);
  for (const int k : {0, 1}) {  // 0: one-sided; 1: frames 0 and 3
    ASSERT_TRUE(estimates[k].has_value()) << k;
    const double dt = frames[k].depth_timestamp - frames[k].timestamp;
    const Pose3d truth = Pose3d::Exp(xi * dt);
    const Pose3d error = truth.Inverse() * *estimates[k];
    EXPECT_LT(error.translation().norm(), 1e-12) << k;
    EXPECT_LT(RotationAngle(error), 1e-12) << k;
  }
  EXPECT_FALSE(estimates[2].has_value());
  EXPECT_FALSE(estimates[3].has_value());
  EXPECT_FALSE(estimates[4].has_value());
  // The same from the timestamps alone (what the fusion has).
  std::vector<FrameTimestamps> timestamps;
  for (const Frame& f : frames) {
    timestamps.push_back({f.timestamp, f.depth_timestamp});
  }
  const std::vector<std::optional<Pose3d>> from_timestamps =
      EstimateColorFromDepth(timestamps, poses, options);
  ASSERT_EQ(from_timestamps.size(), estimates.size());
  for (size_t k = 0; k < estimates.size(); ++k) {
    ASSERT_EQ(from_timestamps[k].has_value(), estimates[k].has_value()) << k;
    if (estimates[k]) {
      EXPECT_EQ(from_timestamps[k]->translation(), estimates[k]->translation());
      EXPECT_EQ(from_timestamps[k]->rotation().coeffs(),
                estimates[k]->rotation().coeffs());
    }
  }
  // A missing frame counts as a frame without a pose.
  pointers[1] = nullptr;
  EXPECT_FALSE(EstimateColorFromDepth(pointers, poses, options)[1]);
  EXPECT_TRUE(EstimateColorFromDepth(pointers, poses, options)[0]);
  pointers[1] = &frames[1];
  options.compensate = false;
  for (const auto& e : EstimateColorFromDepth(pointers, poses, options)) {
    EXPECT_FALSE(e.has_value());
  }
  // A lone frame has no neighbour; neighbours too far apart in time do not
  // count.
  EXPECT_FALSE(EstimateColorFromDepth({pointers[0]}, {poses[0]}, {})[0]);
  options.compensate = true;
  options.max_neighbor_dt_s = 0.01;
  EXPECT_FALSE(EstimateColorFromDepth(pointers, poses, options)[0]);
}

// A tilted plane n . x = d (camera frame of the colour-time camera).
struct Plane {
  Vector3d normal;
  double distance;
  // Depth (z) of the plane along pixel (u, v) of `camera` placed at
  // color_from_cam.
  double DepthAt(const CameraIntrinsics& camera, const Pose3d& color_from_cam,
                 double u, double v) const {
    const Vector3d ray = camera.Unproject<double>(u, v, 1.0);
    const Vector3d n = color_from_cam.rotation().inverse() * normal;
    const double d = distance - normal.dot(color_from_cam.translation());
    return d / n.dot(ray);
  }
};

TEST(DepthTiming, RelocatedKeypointAndWarpedCacheLieOnAPlane) {
  CameraIntrinsics camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 525.0;
  camera.cx = 319.5;
  camera.cy = 239.5;
  const Plane plane{Vector3d(0.2, -0.3, -1.0).normalized(), -1.4};
  Vector6d xi;
  xi << 0.01, -0.02, 0.005, 0.006, -0.003, 0.008;  // ~1 cm, 1.3 degrees
  const Pose3d color_from_depth = Pose3d::Exp(xi);
  const Vector3d normal_in_depth =
      color_from_depth.rotation().inverse() * plane.normal;
  DepthTimingOptions options;
  double uncompensated_worst = 0.0;
  for (const double u : {40.5, 320.0, 600.25}) {
    for (const double v : {30.0, 241.7, 450.0}) {
      const Eigen::Vector2f pixel(u, v);
      const double z_depth = plane.DepthAt(camera, color_from_depth, u, v);
      const Vector3d lifted = camera.Unproject<double>(u, v, z_depth);
      const Vector3d truth = camera.Unproject<double>(
          u, v, plane.DepthAt(camera, Pose3d::Identity(), u, v));
      const Vector3d relocated = RelocateLiftedPoint(
          camera, pixel, lifted, normal_in_depth.cast<float>(),
          color_from_depth, options);
      EXPECT_LT((relocated - truth).norm(), 1e-7);  // float normal
      uncompensated_worst =
          std::max(uncompensated_worst, (lifted - truth).norm());
      // Without a normal: the moved point's depth on the keypoint's ray.
      const Vector3d no_normal =
          RelocateLiftedPoint(camera, pixel, lifted, Vector3f::Constant(NAN),
                              color_from_depth, options);
      EXPECT_NEAR(no_normal.z(), (color_from_depth * lifted).z(), 1e-12);
      EXPECT_NEAR(no_normal.x() / no_normal.z(), (u - camera.cx) / camera.fx,
                  1e-12);
    }
  }
  EXPECT_GT(uncompensated_worst, 0.005);

  // The dense cache of the plane seen by the depth camera, warped.
  DenseFrame dense;
  dense.width = 80;
  dense.height = 60;
  dense.camera = camera.Scaled(80, 60);
  dense.depth.resize(80 * 60);
  dense.normals.resize(80 * 60);
  for (int v = 0; v < 60; ++v) {
    for (int u = 0; u < 80; ++u) {
      dense.depth[dense.Index(u, v)] = static_cast<float>(
          plane.DepthAt(dense.camera, color_from_depth, u, v));
      dense.normals[dense.Index(u, v)] = normal_in_depth.cast<float>();
    }
  }
  const DenseFrame warped = WarpDenseFrame(dense, color_from_depth, options);
  int checked = 0;
  double before_worst = 0.0;
  for (int v = 3; v < 57; ++v) {
    for (int u = 3; u < 77; ++u) {
      const size_t i = dense.Index(u, v);
      ASSERT_TRUE(warped.HasValidPoint(i)) << u << "," << v;
      const double truth =
          plane.DepthAt(dense.camera, Pose3d::Identity(), u, v);
      // Inverse depth is interpolated (exact on a plane); the fixed point
      // stops within 1e-3 pixel, ~1e-5 m on this slanted plane.
      EXPECT_NEAR(warped.depth[i], truth, 3e-5);
      before_worst = std::max(before_worst, std::abs(dense.depth[i] - truth));
      EXPECT_LT((warped.normals[i].cast<double>() - plane.normal).norm(), 1e-6);
      ++checked;
    }
  }
  EXPECT_GT(checked, 3500);
  EXPECT_GT(before_worst, 0.005);
}

TEST(DepthTiming, CompensatedFrameIsAtColourTimeOnce) {
  Frame frame;
  frame.timestamp = 10.0;
  frame.depth_timestamp = 10.012;
  frame.camera.width = 640;
  frame.camera.height = 480;
  frame.camera.fx = frame.camera.fy = 525.0;
  frame.camera.cx = 319.5;
  frame.camera.cy = 239.5;
  Keypoint keypoint;
  keypoint.pixel = Eigen::Vector2f(100.0f, 200.0f);
  keypoint.point_in_cam = frame.camera.Unproject<double>(100.0, 200.0, 1.5);
  frame.keypoints.push_back(keypoint);
  const Pose3d motion(Eigen::Quaterniond::Identity(), Vector3d(0, 0, 0.004));
  CompensateDepthTime(motion, {}, &frame);
  EXPECT_EQ(frame.depth_timestamp, frame.timestamp);
  // No dense cache: the depth is moved along the axis, the ray kept.
  EXPECT_NEAR(frame.keypoints[0].point_in_cam.z(), 1.504, 1e-12);
  std::vector<const Frame*> frames = {&frame, &frame};
  const std::vector<std::optional<Pose3d>> poses = {Pose3d::Identity(),
                                                    Pose3d::Identity()};
  EXPECT_FALSE(EstimateColorFromDepth(frames, poses, {})[0]);
}

TEST(DepthTimingOptions, ValidateNamesTheKey) {
  std::string error;
  EXPECT_TRUE(DepthTimingOptions().Validate(&error)) << error;
  DepthTimingOptions options;
  options.max_offset_s = -1.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "max_offset_s = -1; must be > 0 and finite");
  options = DepthTimingOptions();
  options.min_offset_s = 0.1;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("min_offset_s = 0.1", 0), 0u) << error;
  options = DepthTimingOptions();
  options.max_neighbor_dt_s = 0.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("max_neighbor_dt_s = 0", 0), 0u) << error;
  options = DepthTimingOptions();
  options.max_depth_jump = -0.1;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("max_depth_jump", 0), 0u) << error;
  options = DepthTimingOptions();
  options.min_ray_normal_cos = 1.5;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("min_ray_normal_cos = 1.5", 0), 0u) << error;
}

// The synthetic room at 320x240 without noise, the depth rendered 15 ms
// after the colour on the fast trajectory: the motion comes from the
// neighbours' colour-time poses (GT here; the bundler uses its own), and the
// reference is what the colour-time camera sees (depth rendered at the
// colour pose).
TEST(DepthTiming, SyntheticLiftAndCacheErrorsShrink) {
  SyntheticSequenceOptions options = testing::SyntheticTestOptions(12, 320);
  options.trajectory.preset = TrajectoryPreset::kFast;
  options.depth_time_offset_s = 0.015;
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::MakeSyntheticSequence(options);
  FrameOptions frame_options;
  frame_options.depth_distorted = false;
  FeatureOptions feature_options;
  feature_options.max_num_features = 400;
  std::vector<Frame> frames;
  for (int k = 0; k < sequence->NumFrames(); ++k) {
    frames.push_back(MakeFrame(testing::ReadFrameOrDie(*sequence, k),
                               sequence->info().camera, frame_options,
                               feature_options)
                         .value());
  }
  std::vector<const Frame*> pointers;
  std::vector<std::optional<Pose3d>> poses;
  for (const Frame& f : frames) {
    pointers.push_back(&f);
    poses.push_back(sequence->WorldFromCam(f.id));
  }
  DepthTimingOptions timing;
  const std::vector<std::optional<Pose3d>> motion =
      EstimateColorFromDepth(pointers, poses, timing);
  std::vector<double> lift_before, lift_after, cache_before, cache_after;
  double motion_sum = 0.0;
  for (int k = 1; k + 1 < sequence->NumFrames(); ++k) {
    ASSERT_TRUE(motion[k].has_value()) << k;
    const Pose3d truth =
        sequence->WorldFromCam(k).Inverse() * sequence->WorldFromDepthCam(k);
    const Pose3d error = truth.Inverse() * *motion[k];
    EXPECT_LT(error.translation().norm(),
              0.1 * truth.translation().norm() + 1e-4)
        << k;
    motion_sum += truth.translation().norm();
    // What the colour-time camera sees: depth rendered at its pose.
    cv::Mat depth_at_color;
    sequence->renderer().RenderDepth(sequence->WorldFromCam(k), 0,
                                     &depth_at_color, nullptr);
    const RgbdFrame rgbd = testing::ReadFrameOrDie(*sequence, k);
    const Frame reference =
        MakeFrame(rgbd.color, depth_at_color, sequence->info().camera,
                  frame_options, feature_options)
            .value();
    Frame compensated = frames[k];
    CompensateDepthTime(*motion[k], timing, &compensated);
    ASSERT_EQ(compensated.keypoints.size(), frames[k].keypoints.size());
    for (size_t p = 0; p < frames[k].keypoints.size(); ++p) {
      const Keypoint& key = frames[k].keypoints[p];
      const int u = static_cast<int>(std::lround(key.pixel.x()));
      const int v = static_cast<int>(std::lround(key.pixel.y()));
      const float z = depth_at_color.at<float>(v, u);
      if (!(z > 0.0f)) continue;
      const Vector3d seen =
          compensated.camera.Unproject<double>(key.pixel.x(), key.pixel.y(), z);
      lift_before.push_back((key.point_in_cam - seen).norm());
      lift_after.push_back(
          (compensated.keypoints[p].point_in_cam - seen).norm());
    }
    for (int i = 0; i < reference.dense.NumPixels(); ++i) {
      if (!reference.dense.HasValidDepth(i) ||
          !frames[k].dense.HasValidDepth(i) ||
          !compensated.dense.HasValidDepth(i)) {
        continue;
      }
      cache_before.push_back(
          std::abs(frames[k].dense.depth[i] - reference.dense.depth[i]));
      cache_after.push_back(
          std::abs(compensated.dense.depth[i] - reference.dense.depth[i]));
    }
  }
  const double mean_motion = motion_sum / (sequence->NumFrames() - 2);
  std::cout << "camera motion over the 15 ms offset: " << 1000.0 * mean_motion
            << " mm mean\n"
            << "keypoint lift error vs colour-time depth, median: "
            << 1000.0 * Median(lift_before) << " -> "
            << 1000.0 * Median(lift_after) << " mm (" << lift_before.size()
            << " keypoints)\n"
            << "dense cache depth error, median: "
            << 1000.0 * Median(cache_before) << " -> "
            << 1000.0 * Median(cache_after) << " mm (" << cache_before.size()
            << " pixels)\n";
  ASSERT_GT(lift_before.size(), 1000u);
  ASSERT_GT(cache_before.size(), 10000u);
  EXPECT_GT(Median(lift_before), 0.002);
  EXPECT_LT(Median(lift_after), 0.25 * Median(lift_before));
  EXPECT_LT(Median(cache_after), 0.5 * Median(cache_before));
}

}  // namespace
}  // namespace bundle
