#include "residuals/noise_aware_keypoint_residual.h"

#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "tests/residuals/jacobian_check.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

// A point in front of a camera: depth 0.5-4 m.
Vector3d RandomPointInView(std::mt19937* rng) {
  std::uniform_real_distribution<double> lateral(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(0.5, 4.0);
  const double z = depth(*rng);
  return Vector3d(0.5 * z * lateral(*rng), 0.4 * z * lateral(*rng), z);
}

TEST(NoiseAwareKeypointResidual, AnalyticMatchesAutoDiffAndNumeric) {
  std::mt19937 rng(15);
  const KeypointNoiseModel model;
  for (int trial = 0; trial < 50; ++trial) {
    double x_i[7];
    double x_j[7];
    const Pose3d pose_i = testing::RandomPose(&rng, M_PI, 2.0);
    const Pose3d pose_j = testing::RandomPose(&rng, M_PI, 2.0);
    pose_i.ToParameters(x_i);
    pose_j.ToParameters(x_j);
    const Vector3d p_i = RandomPointInView(&rng);
    const Vector3d p_j = RandomPointInView(&rng);
    const Matrix3d S = KeypointSqrtInformation(
        pose_i.RotationMatrix(), p_i, pose_j.RotationMatrix(), p_j, model);
    const NoiseAwareKeypointResidual functor(p_i, p_j, S);
    const NoiseAwareKeypointResidualAnalytic analytic(p_i, p_j, S);
    testing::JacobianSet<3> a;
    ASSERT_TRUE(analytic.Evaluate(x_i, x_j, a.residual.data(),
                                  a.jacobian_i.data(), a.jacobian_j.data()));
    const auto ad = testing::AutoDiffTangentJacobians<3>(functor, x_i, x_j);
    const auto nd = testing::NumericTangentJacobians<3>(
        [&](const double* xi, const double* xj, double* r) {
          analytic.Evaluate(xi, xj, r, nullptr, nullptr);
        },
        x_i, x_j);
    // Whitened residuals are large (metres over millimetres): relative.
    const double scale = 1.0 + a.jacobian_i.norm() + a.jacobian_j.norm();
    EXPECT_LT((a.residual - ad.residual).norm(),
              1e-12 * (1.0 + a.residual.norm()));
    EXPECT_LT((a.jacobian_i - ad.jacobian_i).norm(), 1e-10 * scale);
    EXPECT_LT((a.jacobian_j - ad.jacobian_j).norm(), 1e-10 * scale);
    EXPECT_LT((a.jacobian_i - nd.jacobian_i).norm(), 1e-6 * scale);
    EXPECT_LT((a.jacobian_j - nd.jacobian_j).norm(), 1e-6 * scale);
    // Ceres' autodiff cost function gives the same residual.
    std::unique_ptr<ceres::CostFunction> cost(
        NoiseAwareKeypointResidual::Create(p_i, p_j, S));
    const double* parameters[2] = {x_i, x_j};
    Vector3d r_ceres;
    ASSERT_TRUE(cost->Evaluate(parameters, r_ceres.data(), nullptr));
    EXPECT_LT((a.residual - r_ceres).norm(), 1e-12 * (1.0 + a.residual.norm()));
  }
}

TEST(NoiseAwareKeypointResidual, WhitensByTheKinectCovariance) {
  const KeypointNoiseModel model;
  // On the optical axis at 2 m: axial sigma 0.0028 * 4, lateral 0.002 * 2.
  const Vector3d p(0.0, 0.0, 2.0);
  const Matrix3d C = KeypointCovariance(p, model);
  EXPECT_NEAR(std::sqrt(C(2, 2)), 0.0112, 1e-12);
  EXPECT_NEAR(std::sqrt(C(0, 0)), 0.004, 1e-12);
  EXPECT_NEAR(C(0, 2), 0.0, 1e-15);
  // Both cameras identical: Sigma = 2 C, and S^T S = Sigma^-1.
  const Matrix3d I = Matrix3d::Identity();
  const Matrix3d S = KeypointSqrtInformation(I, p, I, p, model);
  EXPECT_LT(((S.transpose() * S) * (2.0 * C) - I).norm(), 1e-9);
  // An error along the ray costs less than the same error across it.
  const NoiseAwareKeypointResidualAnalytic along(p + Vector3d(0, 0, 0.01), p,
                                                 S);
  const NoiseAwareKeypointResidualAnalytic across(p + Vector3d(0.01, 0, 0), p,
                                                  S);
  double identity[7];
  Pose3d().ToParameters(identity);
  Vector3d r_along;
  Vector3d r_across;
  along.Evaluate(identity, identity, r_along.data(), nullptr, nullptr);
  across.Evaluate(identity, identity, r_across.data(), nullptr, nullptr);
  EXPECT_NEAR(r_along.norm(), 0.01 / (std::sqrt(2.0) * 0.0112), 1e-9);
  EXPECT_NEAR(r_across.norm(), 0.01 / (std::sqrt(2.0) * 0.004), 1e-9);
  // The floor holds close to the camera.
  const Matrix3d near = KeypointCovariance(Vector3d(0, 0, 0.1), model);
  EXPECT_NEAR(std::sqrt(near(2, 2)), model.min_sigma, 1e-15);
}

// The key relative to the model; its owner puts the section in front
// (bundling_options_test: "refine.sparse_noise.lateral_sigma_at_1m").
TEST(KeypointNoiseModel, ValidateNamesTheKey) {
  KeypointNoiseModel model;
  std::string error;
  EXPECT_TRUE(model.Validate(&error));
  model.min_sigma = 0.0;
  EXPECT_FALSE(model.Validate(&error));
  EXPECT_EQ(error, "min_sigma = 0; must be a finite number > 0");
}

}  // namespace
}  // namespace bundle
