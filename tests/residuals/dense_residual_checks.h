// Checks shared by the dense residual families (point-to-plane, photometric):
// each family's test calls them with its functor and analytic sibling.
#ifndef TESTS_RESIDUALS_DENSE_RESIDUAL_CHECKS_H_
#define TESTS_RESIDUALS_DENSE_RESIDUAL_CHECKS_H_

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/geometry/dense_frame.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/geometry/pose_manifold.h"
#include "residuals/dense_pair.h"
#include "tests/residuals/jacobian_check.h"
#include "tests/testing/dense_room.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace testing {

// Analytic Jacobians equal autodiff (to 1e-9) at every strided pixel of a
// rendered room pair, and central differences where the association does not
// switch inside the step (at least 97% of the non-zero residuals).
template <typename Functor, typename Analytic>
void ExpectAnalyticMatchesAutoDiffAndNumeric() {
  std::mt19937 rng(11);
  const CameraIntrinsics camera = DenseCamera();
  int checked = 0;
  int numeric_agree = 0;
  for (int trial = 0; trial < 4; ++trial) {
    const Pose3d world_from_i = RandomPose(&rng, M_PI, 0.5);
    Vector6d xi;
    xi << RandomVector(&rng, 0.05), RandomVector(&rng, 0.05);
    const Pose3d world_from_j = world_from_i * Pose3d::Exp(xi);
    const DenseFrame frame_i = RenderRoom(world_from_i, camera);
    const DenseFrame frame_j = RenderRoom(world_from_j, camera);
    // Evaluate at poses off the truth so residuals are not all zero.
    Vector6d noise;
    noise << RandomVector(&rng, 0.01), RandomVector(&rng, 0.01);
    double x_i[7];
    double x_j[7];
    (Pose3d::Exp(noise) * world_from_i).ToParameters(x_i);
    world_from_j.ToParameters(x_j);
    for (int pixel = 0; pixel < frame_j.NumPixels(); pixel += 3) {
      const Functor functor(&frame_i, &frame_j, pixel);
      const Analytic analytic(&frame_i, &frame_j, pixel);
      JacobianSet<1> a;
      ASSERT_TRUE(analytic.Evaluate(x_i, x_j, a.residual.data(),
                                    a.jacobian_i.data(), a.jacobian_j.data()));
      const auto ad = AutoDiffTangentJacobians<1>(functor, x_i, x_j);
      ASSERT_NEAR(a.residual[0], ad.residual[0], 1e-12) << pixel;
      ASSERT_LT((a.jacobian_i - ad.jacobian_i).norm(),
                1e-9 * (1 + ad.jacobian_i.norm()))
          << pixel << "\n"
          << a.jacobian_i << "\n"
          << ad.jacobian_i;
      ASSERT_LT((a.jacobian_j - ad.jacobian_j).norm(),
                1e-9 * (1 + ad.jacobian_j.norm()))
          << pixel;
      if (a.residual[0] == 0.0) continue;
      ++checked;
      const auto nd = NumericTangentJacobians<1>(
          [&](const double* pi, const double* pj, double* r) {
            analytic.Evaluate(pi, pj, r, nullptr, nullptr);
          },
          x_i, x_j);
      const double tolerance = 1e-5 * (1 + a.jacobian_i.norm());
      if ((a.jacobian_i - nd.jacobian_i).norm() < tolerance &&
          (a.jacobian_j - nd.jacobian_j).norm() < tolerance) {
        ++numeric_agree;
      }
    }
  }
  // Most pixels are valid; numeric differences agree except where the
  // association (nearest pixel, bilinear cell) switches inside the step.
  EXPECT_GT(checked, 1000);
  EXPECT_GT(numeric_agree, 0.97 * checked)
      << numeric_agree << " of " << checked;
}

// At the true poses the residuals are at the sampling-error level; a pixel
// without depth and a pose putting frame j behind camera i give zero residual
// and Jacobian while Evaluate still returns true.
template <typename Analytic>
void ExpectZeroAtTruthAndInvalidIsZero() {
  std::mt19937 rng(12);
  const CameraIntrinsics camera = DenseCamera();
  const Pose3d world_from_i = RandomPose(&rng, M_PI, 0.5);
  Vector6d xi;
  xi << RandomVector(&rng, 0.03), RandomVector(&rng, 0.03);
  const Pose3d world_from_j = world_from_i * Pose3d::Exp(xi);
  const DenseFrame frame_i = RenderRoom(world_from_i, camera);
  DenseFrame frame_j = RenderRoom(world_from_j, camera);
  double x_i[7];
  double x_j[7];
  world_from_i.ToParameters(x_i);
  world_from_j.ToParameters(x_j);
  double sum_abs = 0;
  int valid = 0;
  for (int pixel = 0; pixel < frame_j.NumPixels(); ++pixel) {
    const Analytic analytic(&frame_i, &frame_j, pixel);
    double r = 0;
    double J_i[6];
    double J_j[6];
    analytic.Evaluate(x_i, x_j, &r, J_i, J_j);
    if (Eigen::Map<Vector6d>(J_i).norm() > 0) ++valid;
    sum_abs += std::abs(r);
  }
  EXPECT_GT(valid, frame_j.NumPixels() / 2);
  // At the true poses residuals are at the level of the sampling error.
  EXPECT_LT(sum_abs / valid, 0.01);
  // A pixel without depth gives zero residual and Jacobian, and true.
  frame_j.depth[100] = 0.0f;
  const Analytic invalid(&frame_i, &frame_j, 100);
  double r = 1;
  double J_i[6] = {1, 1, 1, 1, 1, 1};
  double J_j[6] = {1, 1, 1, 1, 1, 1};
  EXPECT_TRUE(invalid.Evaluate(x_i, x_j, &r, J_i, J_j));
  EXPECT_EQ(r, 0.0);
  EXPECT_EQ(Eigen::Map<Vector6d>(J_i).norm() + Eigen::Map<Vector6d>(J_j).norm(),
            0.0);
  // A pose putting frame j's points behind camera i: all invalid.
  double behind[7];
  (world_from_i * Pose3d(QuaternionExp(Vector3d(0, M_PI, 0)), Vector3d::Zero()))
      .ToParameters(behind);
  int still_valid = 0;
  for (int pixel = 0; pixel < frame_j.NumPixels(); ++pixel) {
    const Analytic analytic(&frame_i, &frame_j, pixel);
    double value = 0;
    analytic.Evaluate(behind, x_j, &value, nullptr, nullptr);
    if (value != 0.0) ++still_valid;
  }
  EXPECT_EQ(still_valid, 0);
}

// The pair path (residuals/dense_pair.h) reproduces the per-pixel analytic
// residual at every pixel of a rendered pair (the same residual bits, the
// Jacobians U B to 1e-12), including invalid pixels; frozen at the poses it
// gives the same residuals, and frozen residuals are smooth: their
// Jacobians agree with central differences at every pixel (the live ones
// only where the association does not switch inside the step).
template <typename Analytic, typename PairAnalytic>
void ExpectPairMatchesPerPixelAndFrozenIsSmooth() {
  std::mt19937 rng(13);
  const CameraIntrinsics camera = DenseCamera();
  int valid = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const Pose3d world_from_i = RandomPose(&rng, M_PI, 0.5);
    Vector6d xi;
    xi << RandomVector(&rng, 0.05), RandomVector(&rng, 0.05);
    const Pose3d world_from_j = world_from_i * Pose3d::Exp(xi);
    const DenseFrame frame_i = RenderRoom(world_from_i, camera);
    DenseFrame frame_j = RenderRoom(world_from_j, camera);
    frame_j.depth[7] = 0.0f;  // an invalid pixel among the rows
    Vector6d noise;
    noise << RandomVector(&rng, 0.01), RandomVector(&rng, 0.01);
    double x_i[7];
    double x_j[7];
    (Pose3d::Exp(noise) * world_from_i).ToParameters(x_i);
    world_from_j.ToParameters(x_j);
    std::vector<int> pixels;
    for (int pixel = 0; pixel < frame_j.NumPixels(); pixel += 2) {
      pixels.push_back(pixel);
    }
    const int m = static_cast<int>(pixels.size());
    const PairAnalytic pair(&frame_i, &frame_j);
    std::vector<double> r(m);
    std::vector<double> u(6 * m);
    std::vector<DenseAssociation> association(m);
    pair.Evaluate(x_i, x_j, pixels.data(), m, nullptr, r.data(), u.data(),
                  association.data());
    using Block = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
    Block B_i;
    Block B_j;
    DensePairJacobianFactors(x_i, x_j, B_i.data(), B_j.data());
    for (int k = 0; k < m; ++k) {
      const Analytic analytic(&frame_i, &frame_j, pixels[k]);
      JacobianSet<1> a;
      ASSERT_TRUE(analytic.Evaluate(x_i, x_j, a.residual.data(),
                                    a.jacobian_i.data(), a.jacobian_j.data()));
      ASSERT_EQ(r[k], a.residual[0]) << pixels[k];
      const Eigen::Map<const Eigen::Matrix<double, 1, 6>> u_k(&u[6 * k]);
      const Eigen::Matrix<double, 1, 6> J_i = u_k * B_i;
      const Eigen::Matrix<double, 1, 6> J_j = u_k * B_j;
      ASSERT_LT((J_i - a.jacobian_i).norm(), 1e-12 * (1 + J_i.norm()))
          << pixels[k] << "\n"
          << J_i << "\n"
          << a.jacobian_i;
      ASSERT_LT((J_j - a.jacobian_j).norm(), 1e-12 * (1 + J_j.norm()))
          << pixels[k];
      if (association[k] == kNoAssociation) {
        ASSERT_EQ(u_k.norm(), 0.0) << pixels[k];
        ASSERT_EQ(r[k], 0.0) << pixels[k];
      }
      if (association[k] != kNoAssociation) ++valid;
    }
    // Frozen at these poses: the same residuals.
    std::vector<double> frozen_r(m);
    pair.Evaluate(x_i, x_j, pixels.data(), m, association.data(),
                  frozen_r.data(), nullptr, nullptr);
    for (int k = 0; k < m; ++k) {
      ASSERT_NEAR(frozen_r[k], r[k], 1e-15 * (1 + std::abs(r[k]))) << pixels[k];
    }
    // Frozen: analytic = central differences at every row.
    std::vector<double> frozen_u(6 * m);
    pair.Evaluate(x_i, x_j, pixels.data(), m, association.data(),
                  frozen_r.data(), frozen_u.data(), nullptr);
    const double h = 1e-6;
    for (int pose = 0; pose < 2; ++pose) {
      for (int d = 0; d < 6; ++d) {
        double delta[6] = {0, 0, 0, 0, 0, 0};
        double plus_x[7];
        double minus_x[7];
        const double* x = pose == 0 ? x_i : x_j;
        delta[d] = h;
        PosePlus(x, delta, plus_x);
        delta[d] = -h;
        PosePlus(x, delta, minus_x);
        std::vector<double> plus(m);
        std::vector<double> minus(m);
        pair.Evaluate(pose == 0 ? plus_x : x_i, pose == 0 ? x_j : plus_x,
                      pixels.data(), m, association.data(), plus.data(),
                      nullptr, nullptr);
        pair.Evaluate(pose == 0 ? minus_x : x_i, pose == 0 ? x_j : minus_x,
                      pixels.data(), m, association.data(), minus.data(),
                      nullptr, nullptr);
        const Block& B = pose == 0 ? B_i : B_j;
        for (int k = 0; k < m; ++k) {
          const Eigen::Map<const Eigen::Matrix<double, 1, 6>> u_k(
              &frozen_u[6 * k]);
          const double analytic = (u_k * B)(d);
          const double numeric = (plus[k] - minus[k]) / (2 * h);
          ASSERT_NEAR(analytic, numeric, 1e-5 * (1 + std::abs(analytic)))
              << "pixel " << pixels[k] << " pose " << pose << " dim " << d;
        }
      }
    }
  }
  EXPECT_GT(valid, 1000);
}

}  // namespace testing
}  // namespace bundle

#endif  // TESTS_RESIDUALS_DENSE_RESIDUAL_CHECKS_H_
