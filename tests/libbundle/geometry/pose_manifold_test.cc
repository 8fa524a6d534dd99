#include "libbundle/geometry/pose_manifold.h"

#include <random>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "tests/testing/testing.h"

namespace bundle {
namespace {

TEST(PoseManifold, PlusIsALeftUpdateOfRotationAndTranslation) {
  std::mt19937 rng(1);
  for (int i = 0; i < 50; ++i) {
    const Pose3d world_from_cam = testing::RandomPose(&rng);
    const Vector3d dtheta = testing::RandomVector(&rng, 0.5);
    const Vector3d dt = testing::RandomVector(&rng, 0.5);
    double x[kPoseParameterSize];
    world_from_cam.ToParameters(x);
    const double delta[kPoseTangentSize] = {dtheta.x(), dtheta.y(), dtheta.z(),
                                            dt.x(),     dt.y(),     dt.z()};
    double x_plus[kPoseParameterSize];
    PosePlus(x, delta, x_plus);
    const Pose3d moved = Pose3d::FromParameters(x_plus);
    const Eigen::Matrix3d expected_rotation =
        QuaternionExp(dtheta).toRotationMatrix() * internal::PoseRotation(x);
    EXPECT_LT((internal::PoseRotation(x_plus) - expected_rotation).norm(),
              1e-12);
    EXPECT_LT(
        (moved.translation() - (world_from_cam.translation() + dt)).norm(),
        1e-12);
  }
}

TEST(PoseManifold, ZeroDeltaKeepsThePoseAndJetsWork) {
  std::mt19937 rng(2);
  double x[kPoseParameterSize];
  testing::RandomPose(&rng).ToParameters(x);
  const double zero[kPoseTangentSize] = {};
  double x_plus[kPoseParameterSize];
  PosePlus(x, zero, x_plus);
  for (int k = 0; k < kPoseParameterSize; ++k) {
    EXPECT_NEAR(x_plus[k], x[k], 1e-15) << k;
  }
  // On jets: d(x [+] delta)/d(delta_t) at 0 is the identity on translation.
  using Jet = ceres::Jet<double, kPoseTangentSize>;
  Jet x_jet[kPoseParameterSize], delta_jet[kPoseTangentSize],
      plus_jet[kPoseParameterSize];
  for (int k = 0; k < kPoseParameterSize; ++k) x_jet[k] = Jet(x[k]);
  for (int k = 0; k < kPoseTangentSize; ++k) delta_jet[k] = Jet(0.0, k);
  PosePlus(x_jet, delta_jet, plus_jet);
  for (int k = 0; k < 3; ++k) {
    for (int d = 0; d < kPoseTangentSize; ++d) {
      EXPECT_EQ(plus_jet[4 + k].v[d], d == 3 + k ? 1.0 : 0.0);
    }
  }
}

}  // namespace
}  // namespace bundle
