// Keypoints of a camera with lens distortion, on the synthetic room whose
// colour images carry the distortion while depth is rendered on the
// undistorted pinhole grid (libbundle/synth/synthetic_sequence.h), so the
// lifted 3-D points can be checked against the exact, noise-free depth.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/features/feature_extractor.h"
#include "tests/testing/synthetic.h"

namespace bundle {
namespace {

struct LiftErrors {
  int num_keypoints = 0;
  double fraction_within_1cm = 0.0;
  double median = 0.0;  // metres
};

// Distance of every keypoint's point_in_cam from the GT point of its pixel:
// the noise-free depth at the nearest pixel of the pinhole grid.
LiftErrors MeasureLift(const Frame& frame, const cv::Mat& true_depth,
                       const CameraIntrinsics& pinhole) {
  std::vector<double> errors;
  for (const Keypoint& kp : frame.keypoints) {
    const int u = static_cast<int>(std::lround(kp.pixel.x()));
    const int v = static_cast<int>(std::lround(kp.pixel.y()));
    const float d = true_depth.at<float>(v, u);
    if (!(d > 0.0f)) continue;
    const Vector3d truth =
        pinhole.Unproject<double>(kp.pixel.x(), kp.pixel.y(), d);
    errors.push_back((kp.point_in_cam - truth).norm());
  }
  LiftErrors out;
  out.num_keypoints = static_cast<int>(errors.size());
  if (errors.empty()) return out;
  out.fraction_within_1cm =
      static_cast<double>(std::count_if(errors.begin(), errors.end(),
                                        [](double e) { return e < 0.01; })) /
      errors.size();
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2,
                   errors.end());
  out.median = errors[errors.size() / 2];
  return out;
}

TEST(DistortedCamera, KeypointsLiftToTheGroundTruthSurface) {
  SyntheticSequenceOptions options =
      testing::SyntheticTestOptions(1, 640, /*kinect_noise=*/false);
  // TUM freiburg1's colour lens (configs/cameras/tum_fr1.yaml).
  options.camera.k1 = 0.262383;
  options.camera.k2 = -0.953104;
  options.camera.p1 = -0.005358;
  options.camera.p2 = 0.002628;
  options.camera.k3 = 1.163314;
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::MakeSyntheticSequence(options);
  const RgbdFrame rgbd = testing::ReadFrameOrDie(*sequence, 0);
  const CameraIntrinsics& camera = sequence->info().camera;
  ASSERT_TRUE(camera.HasDistortion());
  const CameraIntrinsics pinhole = camera.Undistorted();

  FrameOptions frame_options;
  frame_options.depth_distorted = false;  // how the synthetic depth is made
  const Frame frame =
      MakeFrame(rgbd.color, rgbd.depth, camera, frame_options, {}).value();
  const LiftErrors right = MeasureLift(frame, rgbd.depth, pinhole);
  EXPECT_GT(right.num_keypoints, 300);
  EXPECT_GE(right.fraction_within_1cm, 0.98);  // 0.985 measured
  EXPECT_LT(right.median, 0.0005);             // 0.12 mm measured

  // Treating the pinhole depth as distorted resamples it a second time: the
  // depth of a keypoint then comes from up to tens of pixels away.
  frame_options.depth_distorted = true;
  const Frame wrong_frame =
      MakeFrame(rgbd.color, rgbd.depth, camera, frame_options, {}).value();
  const LiftErrors wrong = MeasureLift(wrong_frame, rgbd.depth, pinhole);
  std::cout << "keypoints within 1 cm of GT: " << right.fraction_within_1cm
            << " (median " << 1e3 * right.median << " mm) with the depth on "
            << "the pinhole grid, " << wrong.fraction_within_1cm << " (median "
            << 1e3 * wrong.median << " mm) if it is taken as distorted\n";
  // Measured: 0.94 within 1 cm, median 3.75 mm (30 times the error).
  EXPECT_GT(wrong.median, 10.0 * right.median);
  EXPECT_LT(wrong.fraction_within_1cm, right.fraction_within_1cm);
}

TEST(DistortedCamera, WithoutDistortionTheFlagChangesNothing) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::MakeSyntheticSequence(
          testing::SyntheticTestOptions(1, 320, /*kinect_noise=*/false));
  const RgbdFrame rgbd = testing::ReadFrameOrDie(*sequence, 0);
  FrameOptions a;
  FrameOptions b;
  b.depth_distorted = false;
  const Frame fa =
      MakeFrame(rgbd.color, rgbd.depth, sequence->info().camera, a, {}).value();
  const Frame fb =
      MakeFrame(rgbd.color, rgbd.depth, sequence->info().camera, b, {}).value();
  ASSERT_EQ(fa.keypoints.size(), fb.keypoints.size());
  for (size_t k = 0; k < fa.keypoints.size(); ++k) {
    EXPECT_EQ(fa.keypoints[k].point_in_cam, fb.keypoints[k].point_in_cam);
  }
}

}  // namespace
}  // namespace bundle
