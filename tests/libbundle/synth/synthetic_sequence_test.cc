#include "libbundle/synth/synthetic_sequence.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/testing/synthetic.h"

namespace bundle {
namespace {

using testing::InterpolateGroundTruth;
using testing::MakeSyntheticSequence;
using testing::SyntheticTestOptions;

double Median(std::vector<double> v) {
  CHECK(!v.empty());
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Disagreement {
  double median_abs_m = 0.0;       // median |z_j(observed) - z_j(predicted)|
  double median_normalized = 0.0;  // the same over sqrt(sigma_i^2+sigma_j^2)
  int count = 0;
};

// Back-projects the depth of frame i with world_from_depth_i into frame j
// (world_from_depth_j) and compares the predicted depth with frame j's
// depth, sampled bilinearly where its four neighbours are valid and agree.
// Differences beyond 5 cm are occlusions, not measurements, and are skipped.
Disagreement BackProject(const cv::Mat& depth_i, const Pose3d& world_from_i,
                         const cv::Mat& depth_j, const Pose3d& world_from_j,
                         const CameraIntrinsics& camera,
                         const SensorOptions& sensor) {
  const Pose3d j_from_i = world_from_j.Inverse() * world_from_i;
  std::vector<double> abs_diff;
  std::vector<double> normalized;
  for (int v = 0; v < depth_i.rows; v += 2) {
    for (int u = 0; u < depth_i.cols; u += 2) {
      const double z = depth_i.at<float>(v, u);
      if (z <= 0.0) continue;
      const Vector3d p_j = j_from_i * camera.Unproject<double>(u, v, z);
      Vector2d px;
      if (!camera.Project(p_j, &px) || !camera.InImage(px.x(), px.y(), 1.0)) {
        continue;
      }
      const int x0 = static_cast<int>(std::floor(px.x()));
      const int y0 = static_cast<int>(std::floor(px.y()));
      const double ax = px.x() - x0;
      const double ay = px.y() - y0;
      const double z00 = depth_j.at<float>(y0, x0);
      const double z10 = depth_j.at<float>(y0, x0 + 1);
      const double z01 = depth_j.at<float>(y0 + 1, x0);
      const double z11 = depth_j.at<float>(y0 + 1, x0 + 1);
      const double lo = std::min({z00, z10, z01, z11});
      const double hi = std::max({z00, z10, z01, z11});
      if (lo <= 0.0 || hi - lo > 0.05) continue;
      const double observed = (1 - ay) * ((1 - ax) * z00 + ax * z10) +
                              ay * ((1 - ax) * z01 + ax * z11);
      const double diff = observed - p_j.z();
      if (std::abs(diff) > 0.05) continue;
      abs_diff.push_back(std::abs(diff));
      const double s_i = sensor.DepthSigma(z);
      const double s_j = sensor.DepthSigma(observed);
      if (s_i > 0.0) {
        normalized.push_back(std::abs(diff) / std::hypot(s_i, s_j));
      }
    }
  }
  Disagreement d;
  d.count = static_cast<int>(abs_diff.size());
  if (d.count > 0) d.median_abs_m = Median(abs_diff);
  if (!normalized.empty()) d.median_normalized = Median(normalized);
  return d;
}

SyntheticSequenceOptions FullResFast(bool noise) {
  SyntheticSequenceOptions options = SyntheticTestOptions(8, 640, noise);
  options.trajectory.preset = TrajectoryPreset::kFast;
  options.num_threads = 2;
  return options;
}

// Images, intrinsics and poses agree, the depth/colour time offset included:
// depth of frame i, moved into frame j with the GT interpolated to the depth
// timestamps, lands on frame j's depth.
TEST(SyntheticSequence, BackProjectionWithoutNoiseBelowOneMillimetre) {
  const auto seq = MakeSyntheticSequence(FullResFast(false));
  const RgbdFrame fi = testing::ReadFrameOrDie(*seq, 1);
  const RgbdFrame fj = testing::ReadFrameOrDie(*seq, 4);
  const Pose3d depth_i = InterpolateGroundTruth(*seq, fi.info.depth_timestamp);
  const Pose3d depth_j = InterpolateGroundTruth(*seq, fj.info.depth_timestamp);
  const Disagreement d =
      BackProject(fi.depth, depth_i, fj.depth, depth_j, seq->depth_camera(),
                  seq->options().sensor);
  EXPECT_GT(d.count, 30000);
  EXPECT_LT(d.median_abs_m, 0.001);

  // Using the colour timestamps' poses for the depth ignores the 6 ms
  // offset; at ~50 deg/s that is an order of magnitude worse.
  const Disagreement naive = BackProject(
      fi.depth, *fi.info.world_from_cam_gt, fj.depth,
      *fj.info.world_from_cam_gt, seq->depth_camera(), seq->options().sensor);
  EXPECT_GT(naive.median_abs_m, 5.0 * d.median_abs_m);
  RecordProperty("median_mm_interpolated",
                 std::to_string(d.median_abs_m * 1e3));
  RecordProperty("median_mm_colour_pose",
                 std::to_string(naive.median_abs_m * 1e3));
  std::cout << "no noise: median " << d.median_abs_m * 1e3
            << " mm with the depth-timestamp GT, " << naive.median_abs_m * 1e3
            << " mm with the colour-timestamp GT\n";
}

TEST(SyntheticSequence, BackProjectionWithKinectNoiseBelowModelSigma) {
  const auto seq = MakeSyntheticSequence(FullResFast(true));
  const RgbdFrame fi = testing::ReadFrameOrDie(*seq, 1);
  const RgbdFrame fj = testing::ReadFrameOrDie(*seq, 4);
  const Pose3d depth_i = InterpolateGroundTruth(*seq, fi.info.depth_timestamp);
  const Pose3d depth_j = InterpolateGroundTruth(*seq, fj.info.depth_timestamp);
  const Disagreement d =
      BackProject(fi.depth, depth_i, fj.depth, depth_j, seq->depth_camera(),
                  seq->options().sensor);
  EXPECT_GT(d.count, 20000);
  // |difference| of two measurements over their combined sigma: a median of
  // ~0.67 for Gaussian noise; below 1 = within the model's sigma.
  EXPECT_LT(d.median_normalized, 1.0);
  EXPECT_GT(d.median_normalized, 0.3);  // the noise is really there
  std::cout << "kinect noise: median |dz| " << d.median_abs_m * 1e3
            << " mm, median |dz| / sigma " << d.median_normalized << "\n";
}

TEST(SyntheticSequence, SameSeedSameBytesAnyThreadCount) {
  SyntheticSequenceOptions options = SyntheticTestOptions(4, 160, true);
  options.sensor.motion_blur_samples = 2;
  const auto a = MakeSyntheticSequence(options);
  const auto b = MakeSyntheticSequence(options);
  options.seed = 1;
  const auto c = MakeSyntheticSequence(options);
  const SyntheticFrame fa = a->Render(2, 1);
  const SyntheticFrame fb = b->Render(2, 2);
  const SyntheticFrame fc = c->Render(2, 2);
  ASSERT_EQ(fa.frame.color.total(), fb.frame.color.total());
  EXPECT_EQ(std::memcmp(fa.frame.color.data, fb.frame.color.data,
                        fa.frame.color.total() * 3),
            0);
  EXPECT_EQ(std::memcmp(fa.frame.depth.data, fb.frame.depth.data,
                        fa.frame.depth.total() * 4),
            0);
  EXPECT_EQ(a->Frame(3).timestamp, b->Frame(3).timestamp);
  EXPECT_GT(cv::norm(fa.frame.color, fc.frame.color, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(fa.frame.depth, fc.frame.depth, cv::NORM_L1), 0.0);
}

int CountOrb(const cv::Mat& bgr) {
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  std::vector<cv::KeyPoint> keys;
  cv::ORB::create(5000)->detect(gray, keys);
  return static_cast<int>(keys.size());
}

int CountSift(const cv::Mat& bgr) {
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  std::vector<cv::KeyPoint> keys;
  cv::SIFT::create()->detect(gray, keys);
  return static_cast<int>(keys.size());
}

// Textured views give SIFT/ORB plenty; the plain wall gives far fewer.
TEST(SyntheticSequence, KeypointsOnTexturedAndWeakTextureViews) {
  SyntheticSequenceOptions options = SyntheticTestOptions(30, 640, true);
  options.num_threads = 2;
  const auto room = MakeSyntheticSequence(options);
  options.scene = ScenePreset::kCorridor;
  const auto corridor = MakeSyntheticSequence(options);
  for (const cv::Mat& textured :
       {testing::ReadFrameOrDie(*room, 0).color,
        testing::ReadFrameOrDie(*room, 15).color,
        testing::ReadFrameOrDie(*corridor, 0).color}) {
    EXPECT_GE(CountOrb(textured), 500);
    EXPECT_GE(CountSift(textured), 500);
  }
  const int textured_orb = CountOrb(testing::ReadFrameOrDie(*room, 0).color);
  const int textured_sift = CountSift(testing::ReadFrameOrDie(*room, 0).color);

  // Facing the plain east wall (x = 2 m) from 1 m away.
  const Vector3d eye(1.0, 0.0, 1.6);
  const Pose3d world_from_cam(LookAtRotation(eye, Vector3d(2.0, 0.0, 1.6)),
                              eye);
  cv::Mat rgb;
  room->renderer().RenderColor(world_from_cam, 2, &rgb);
  cv::Mat weak;
  ApplyColorModel(options.sensor, rgb, 0.0, options.seed, 99, 2, &weak);
  const int weak_orb = CountOrb(weak);
  const int weak_sift = CountSift(weak);
  EXPECT_LT(weak_orb, textured_orb / 10);
  EXPECT_LT(weak_sift, textured_sift / 10);
  std::cout << "ORB " << textured_orb << " vs " << weak_orb << ", SIFT "
            << textured_sift << " vs " << weak_sift
            << " (textured vs plain wall)\n";
}

double GradientEnergy(const cv::Mat& bgr) {
  cv::Mat gray;
  cv::Mat lap;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::Laplacian(gray, lap, CV_32F);
  return cv::norm(lap, cv::NORM_L2SQR) / lap.total();
}

TEST(SyntheticSequence, MotionBlurSmoothsFastMotion) {
  SyntheticSequenceOptions options = SyntheticTestOptions(6, 320, false);
  options.trajectory.preset = TrajectoryPreset::kFast;
  const auto sharp = MakeSyntheticSequence(options);
  options.sensor.motion_blur_samples = 8;
  options.sensor.exposure_s = 0.03;
  const auto blurred = MakeSyntheticSequence(options);
  const double e_sharp = GradientEnergy(sharp->Render(2, 2).frame.color);
  const double e_blur = GradientEnergy(blurred->Render(2, 2).frame.color);
  EXPECT_LT(e_blur, 0.8 * e_sharp);
}

// Distorted colour images undistort (with the camera's own maps) to the
// pinhole rendering.
TEST(SyntheticSequence, ColourDistortionMatchesCameraModel) {
  SyntheticSequenceOptions options = SyntheticTestOptions(2, 320, false);
  options.camera.k1 = 0.26;
  options.camera.k2 = -0.95;
  options.camera.p1 = -0.005;
  options.camera.p2 = 0.0026;
  options.camera.k3 = 1.16;
  const auto distorted_seq = MakeSyntheticSequence(options);
  const cv::Mat distorted = distorted_seq->Render(0, 2).frame.color;
  options.camera = options.camera.Undistorted();
  const auto pinhole_seq = MakeSyntheticSequence(options);
  const cv::Mat pinhole = pinhole_seq->Render(0, 2).frame.color;

  cv::Mat map_x;
  cv::Mat map_y;
  distorted_seq->color_camera().UndistortionMaps(&map_x, &map_y);
  cv::Mat undistorted;
  cv::remap(distorted, undistorted, map_x, map_y, cv::INTER_LINEAR);
  const cv::Rect interior(32, 24, 256, 192);
  const double error_undistorted =
      cv::norm(undistorted(interior), pinhole(interior), cv::NORM_L1) /
      (interior.area() * 3.0);
  const double error_raw =
      cv::norm(distorted(interior), pinhole(interior), cv::NORM_L1) /
      (interior.area() * 3.0);
  EXPECT_LT(error_undistorted, 6.0);
  EXPECT_GT(error_raw, 2.0 * error_undistorted);
}

TEST(SyntheticSequence, ReaderInterfaceAndTiming) {
  SyntheticSequenceOptions options = SyntheticTestOptions(12, 160, true);
  const auto seq = MakeSyntheticSequence(options);
  const SequenceReader& reader = *seq;
  ASSERT_EQ(reader.NumFrames(), 12);
  EXPECT_EQ(reader.info().format, "synthetic");
  EXPECT_EQ(reader.info().camera.width, 160);
  EXPECT_EQ(reader.info().num_gt_exact, 12);
  for (int i = 0; i < reader.NumFrames(); ++i) {
    const FrameInfo& f = reader.Frame(i);
    EXPECT_EQ(f.index, i);
    ASSERT_TRUE(f.world_from_cam_gt.has_value());
    EXPECT_FALSE(f.gt_interpolated);
    const double offset = f.depth_timestamp - f.timestamp;
    EXPECT_GT(offset, 0.003);
    EXPECT_LT(offset, 0.009);
    if (i > 0) {
      const double dt = f.timestamp - reader.Frame(i - 1).timestamp;
      EXPECT_NEAR(dt, 1.0 / 30.0, 0.0021);
    }
    // Microsecond timestamps, as the TUM lists hold them.
    EXPECT_EQ(std::stod(TumTimestampString(f.timestamp)), f.timestamp);
  }
  // GT is the colour camera's exact pose.
  const Pose3d exact = seq->WorldFromCamAt(reader.Frame(5).timestamp);
  EXPECT_EQ(exact.translation(),
            reader.Frame(5).world_from_cam_gt->translation());

  const StatusOr<RgbdFrame> frame = reader.ReadFrame(3);
  ASSERT_TRUE(frame.ok());
  EXPECT_EQ(frame->color.type(), CV_8UC3);
  EXPECT_EQ(frame->depth.type(), CV_32FC1);
  EXPECT_EQ(frame->color.size(), cv::Size(160, 120));
  EXPECT_EQ(frame->depth.size(), cv::Size(160, 120));
  EXPECT_GT(cv::countNonZero(frame->depth), 0.8 * 160 * 120);
  const StatusOr<RgbdFrame> out_of_range = reader.ReadFrame(12);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_EQ(out_of_range.status().code(), StatusCode::kInvalidArgument);
}

TEST(SyntheticSequence, GtMeshCoversTheScene) {
  SyntheticSequenceOptions options = SyntheticTestOptions(1, 160, false);
  options.mesh_max_edge_m = 0.1;
  const auto seq = MakeSyntheticSequence(options);
  const TriangleMesh mesh = seq->GtMesh();
  ASSERT_TRUE(mesh.HasColors());
  ASSERT_TRUE(mesh.HasNormals());
  Eigen::AlignedBox3f box;
  for (const Vector3f& v : mesh.vertices) box.extend(v);
  EXPECT_NEAR(box.min().x(), -2.0f, 1e-4f);
  EXPECT_NEAR(box.max().x(), 2.0f, 1e-4f);
  EXPECT_NEAR(box.max().z(), 2.5f, 1e-4f);
}

// Hand-held limits: every preset of 300 frames is slowed to within them,
// while without limits the loop and the fast swing exceed them (the
// robustness cases stay as they were).
TEST(SyntheticSequence, SpeedLimitsSlowEveryPreset) {
  for (TrajectoryPreset preset :
       {TrajectoryPreset::kLoop, TrajectoryPreset::kSweep,
        TrajectoryPreset::kFast}) {
    SyntheticSequenceOptions options;
    options.num_frames = 300;
    options.camera = options.camera.Scaled(80, 60);
    options.trajectory.preset = preset;
    StatusOr<std::unique_ptr<SyntheticSequence>> fast =
        SyntheticSequence::Create(options);
    ASSERT_TRUE(fast.ok()) << fast.status().message();
    options.max_speed_m_s = 0.5;
    options.max_rate_deg_s = 60.0;
    StatusOr<std::unique_ptr<SyntheticSequence>> slow =
        SyntheticSequence::Create(options);
    ASSERT_TRUE(slow.ok()) << slow.status().message();
    const TrajectorySpeed& s = (*slow)->speed();
    const std::string name = TrajectoryPresetName(preset);
    EXPECT_LE(s.peak_m_s, 0.5) << name;
    EXPECT_LE(s.peak_deg_s, 60.0) << name;
    EXPECT_GT(s.mean_m_s, 0.0) << name;
    // Not slowed to a standstill: within 25 % of a limit, or untouched.
    const TrajectorySpeed& f = (*fast)->speed();
    const bool untouched = f.peak_m_s <= 0.5 && f.peak_deg_s <= 60.0;
    EXPECT_TRUE(untouched || s.peak_m_s > 0.375 || s.peak_deg_s > 45.0)
        << name << " " << s.peak_m_s << " m/s " << s.peak_deg_s << " deg/s";
    if (preset == TrajectoryPreset::kLoop) {
      EXPECT_GT(f.peak_m_s, 1.0) << "the fast loop moves faster";
    }
    // The sequence's GT is the slowed trajectory.
    const double dt = (*slow)->Frame(1).timestamp - (*slow)->Frame(0).timestamp;
    const double step = ((*slow)->WorldFromCam(1).translation() -
                         (*slow)->WorldFromCam(0).translation())
                            .norm();
    EXPECT_LE(step / dt, 0.5 * 1.1) << name;  // timestamp jitter
  }
}

TEST(SyntheticSequenceOptions, ValidateNamesTheKey) {
  SyntheticSequenceOptions options;
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;
  options.num_frames = 0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "synth.num_frames = 0; must be >= 1");
  options = SyntheticSequenceOptions();
  options.camera.fx = -1.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("synth.camera.fx = -1", 0), 0u) << error;
  options = SyntheticSequenceOptions();
  options.sensor.max_depth_m = -1.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("synth.sensor.max_depth_m = -1", 0), 0u) << error;
  options = SyntheticSequenceOptions();
  options.depth_time_offset_s = 0.05;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error,
            "synth.depth_time_offset_s = 0.05; must be in (-0.02, 0.02)");
  options = SyntheticSequenceOptions();
  options.max_rate_deg_s = -1.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "synth.max_rate_deg_s = -1; must be >= 0 (0 = no limit)");
  options = SyntheticSequenceOptions();
  options.trajectory.shake_translation_m = 1.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("synth.trajectory.shake_translation_m = 1", 0), 0u)
      << error;
  const StatusOr<std::unique_ptr<SyntheticSequence>> bad =
      SyntheticSequence::Create(options);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace bundle
