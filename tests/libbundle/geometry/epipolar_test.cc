#include "libbundle/geometry/epipolar.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tests/testing/testing.h"

namespace bundle {
namespace {

CameraIntrinsics Camera() {
  CameraIntrinsics camera;
  camera.fx = 517.3;
  camera.fy = 516.5;  // fx != fy: pixels, not normalised coordinates
  camera.cx = 318.6;
  camera.cy = 255.3;
  return camera;
}

Vector2d Pixel(const CameraIntrinsics& camera, const Vector3d& point) {
  Vector2d pixel;
  EXPECT_TRUE(camera.Project(point, &pixel));
  return pixel;
}

TEST(Epipolar, TrueMatchesLieOnTheirEpipolarLines) {
  std::mt19937 rng(3);
  const CameraIntrinsics camera = Camera();
  for (int trial = 0; trial < 20; ++trial) {
    const Pose3d cam_i_from_cam_j = testing::RandomPose(&rng, 0.3, 0.5);
    const Eigen::Matrix3d f = FundamentalMatrix(camera, cam_i_from_cam_j);
    for (int k = 0; k < 20; ++k) {
      const Vector3d in_j =
          Vector3d(0.0, 0.0, 2.0) + testing::RandomVector(&rng, 0.8);
      const Vector3d in_i = cam_i_from_cam_j * in_j;
      EXPECT_LT(SampsonDistance(f, Pixel(camera, in_i), Pixel(camera, in_j)),
                1e-9);
    }
  }
}

TEST(Epipolar, Sideways) {
  // Camera j is 10 cm to the right of camera i, same orientation: the
  // epipolar lines are the image rows in both images. A match whose rows
  // differ by d needs a total shift of d split over the two pixels (d/2
  // each), so the distance is d / sqrt(2), whatever the baseline's length.
  const CameraIntrinsics camera = Camera();
  for (const double baseline : {0.1, 2.0}) {
    const Pose3d cam_i_from_cam_j(Eigen::Quaterniond::Identity(),
                                  Vector3d(baseline, 0.0, 0.0));
    const Eigen::Matrix3d f = FundamentalMatrix(camera, cam_i_from_cam_j);
    const Vector3d in_j(0.3, -0.2, 1.7);
    const Vector2d pixel_i = Pixel(camera, cam_i_from_cam_j * in_j);
    const Vector2d pixel_j = Pixel(camera, in_j);
    EXPECT_NEAR(pixel_i.y(), pixel_j.y(), 1e-9);
    for (const double d : {0.5, 3.0}) {
      EXPECT_NEAR(SampsonDistance(f, pixel_i + Vector2d(0.0, d), pixel_j),
                  d / std::sqrt(2.0), 1e-9);
      // Along the line costs nothing.
      EXPECT_LT(SampsonDistance(f, pixel_i + Vector2d(d, 0.0), pixel_j), 1e-9);
    }
  }
}

TEST(Epipolar, WrongPoseShowsInThePixels) {
  // Matches made with one pose, checked under a pose whose translation
  // direction is 5 degrees off: errors of pixels, not of hundredths.
  std::mt19937 rng(4);
  const CameraIntrinsics camera = Camera();
  const Pose3d truth(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Vector3d::UnitY())),
      Vector3d(0.1, 0.02, 0.03));
  const Pose3d wrong(truth.rotation(),
                     Eigen::AngleAxisd(5.0 * M_PI / 180.0, Vector3d::UnitZ()) *
                         truth.translation());
  const Eigen::Matrix3d f_true = FundamentalMatrix(camera, truth);
  const Eigen::Matrix3d f_wrong = FundamentalMatrix(camera, wrong);
  double sum_true = 0.0, sum_wrong = 0.0;
  for (int k = 0; k < 50; ++k) {
    const Vector3d in_j =
        Vector3d(0.0, 0.0, 1.5) + testing::RandomVector(&rng, 0.5);
    const Vector2d pixel_i = Pixel(camera, truth * in_j);
    const Vector2d pixel_j = Pixel(camera, in_j);
    sum_true += SampsonDistance(f_true, pixel_i, pixel_j);
    sum_wrong += SampsonDistance(f_wrong, pixel_i, pixel_j);
  }
  EXPECT_LT(sum_true / 50, 1e-9);
  EXPECT_GT(sum_wrong / 50, 1.0);
}

TEST(Epipolar, UndefinedWithoutTranslation) {
  const Pose3d rotation_only(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Vector3d::UnitX())),
      Vector3d::Zero());
  const Eigen::Matrix3d f = FundamentalMatrix(Camera(), rotation_only);
  EXPECT_TRUE(std::isnan(
      SampsonDistance(f, Vector2d(100.0, 100.0), Vector2d(120.0, 90.0))));
}

}  // namespace
}  // namespace bundle
