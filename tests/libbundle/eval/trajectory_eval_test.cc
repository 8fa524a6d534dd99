#include "libbundle/eval/trajectory_eval.h"

#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "tests/testing/testing.h"

namespace bundle {
namespace {

constexpr double kTol = 1e-9;

StampedPose Stamped(double t, const Pose3d& pose, bool valid = true) {
  StampedPose s;
  s.timestamp = t;
  s.world_from_cam = pose;
  s.valid = valid;
  return s;
}

Matrix3d Rz(double angle) {
  return Eigen::AngleAxisd(angle, Vector3d::UnitZ()).toRotationMatrix();
}

TEST(ErrorStats, MatchesNumpy) {
  const ErrorStats s = ComputeErrorStats({3, 1, 4, 1, 5, 9});
  EXPECT_EQ(s.count, 6u);
  EXPECT_NEAR(s.mean, 23.0 / 6, 1e-15);
  EXPECT_NEAR(s.median, 3.5, 1e-15);  // numpy: mean of the middle two
  EXPECT_NEAR(s.rmse, std::sqrt(133.0 / 6), 1e-14);
  const double mean = 23.0 / 6;
  double var = 0;
  for (double v : {3, 1, 4, 1, 5, 9}) var += (v - mean) * (v - mean);
  EXPECT_NEAR(s.std, std::sqrt(var / 6), 1e-14);  // ddof = 0
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 9);
  EXPECT_EQ(ComputeErrorStats({7}).median, 7);
  EXPECT_EQ(ComputeErrorStats({}).count, 0u);
}

TEST(AssociateTimestamps, GreedyBySmallestDifferenceAsEvaluateAte) {
  Trajectory gt = {Stamped(0.0, Pose3d()), Stamped(0.1, Pose3d()),
                   Stamped(0.2, Pose3d())};
  Trajectory est = {Stamped(0.005, Pose3d()), Stamped(0.012, Pose3d()),
                    Stamped(0.19, Pose3d()), Stamped(0.5, Pose3d())};
  auto matches = AssociateTimestamps(gt, est, 0.02, 0.0);
  ASSERT_EQ(matches.size(), 2u);
  EXPECT_EQ(matches[0], std::make_pair(size_t{0}, size_t{0}));
  EXPECT_EQ(matches[1], std::make_pair(size_t{2}, size_t{2}));
  // With an offset of -0.012 s, est 0.012 lands on gt 0 exactly and wins.
  matches = AssociateTimestamps(gt, est, 0.02, -0.012);
  ASSERT_GE(matches.size(), 1u);
  EXPECT_EQ(matches[0], std::make_pair(size_t{0}, size_t{1}));
  // max_difference is strict (values exact in binary).
  const Trajectory gt2 = {Stamped(0.0, Pose3d()), Stamped(0.5, Pose3d())};
  EXPECT_TRUE(
      AssociateTimestamps(gt2, {Stamped(0.25, Pose3d())}, 0.25, 0).empty());
  EXPECT_EQ(
      AssociateTimestamps(gt2, {Stamped(0.25, Pose3d())}, 0.2500001, 0).size(),
      1u);
}

// Ground truth at +-a x, +-b y, +-c z around a centre, estimate = T * (gt +
// radial noise). The noise sums to zero and its cross-covariance with the
// points is symmetric, so the optimal alignment is exactly T^-1 and the ATE
// errors are exactly the noise magnitudes.
struct AteFixture {
  Trajectory gt;
  Trajectory est;
  Pose3d est_from_gt;
  std::vector<double> noise;
};

AteFixture MakeAteFixture(double scale = 1.0) {
  AteFixture f;
  std::mt19937 rng(17);
  f.est_from_gt = testing::RandomPose(&rng, 2.5, 3.0);
  const Vector3d centre(0.7, -1.2, 1.5);
  const double a = 1.0, b = 0.6, c = 0.3;
  const double dx = 0.01, dy = 0.02, dz = 0.03;
  const Vector3d axes[6] = {{a, 0, 0},  {-a, 0, 0}, {0, b, 0},
                            {0, -b, 0}, {0, 0, c},  {0, 0, -c}};
  const double deltas[6] = {dx, dx, dy, dy, dz, dz};
  for (int k = 0; k < 6; ++k) {
    const Pose3d gt_pose(
        Eigen::Quaterniond(testing::RandomPose(&rng).rotation()),
        centre + axes[k]);
    const Vector3d noisy = centre + axes[k] + deltas[k] * axes[k].normalized();
    Pose3d est_pose = f.est_from_gt * Pose3d(gt_pose.rotation(), noisy);
    est_pose.translation() *= scale;
    f.gt.push_back(Stamped(0.1 * k, gt_pose));
    // Estimated timestamps 5 ms late: still associated.
    f.est.push_back(Stamped(0.1 * k + 0.005, est_pose));
    f.noise.push_back(deltas[k]);
  }
  return f;
}

TEST(ComputeAte, HandComputedRigidTransformPlusNoise) {
  AteFixture f = MakeAteFixture();
  // An invalid frame and one far from any ground truth are both ignored.
  f.est.insert(f.est.begin() + 2, Stamped(0.15, Pose3d(), false));
  f.est.push_back(Stamped(5.0, Pose3d()));
  StatusOr<AteResult> ate = ComputeAte(f.gt, f.est);
  ASSERT_TRUE(ate.ok()) << ate.status().ToString();
  EXPECT_EQ(ate->matches.size(), 6u);
  EXPECT_EQ(ate->num_est, 7u);
  EXPECT_EQ(ate->num_est_invalid, 1u);
  EXPECT_EQ(ate->matches[2], std::make_pair(size_t{2}, size_t{3}));
  for (size_t k = 0; k < 6; ++k) EXPECT_NEAR(ate->errors[k], f.noise[k], kTol);
  const ErrorStats& s = ate->translation;
  EXPECT_NEAR(s.rmse, std::sqrt(14.0 / 3.0) * 0.01, kTol);
  EXPECT_NEAR(s.mean, 0.02, kTol);
  EXPECT_NEAR(s.median, 0.02, kTol);
  EXPECT_NEAR(s.std, std::sqrt(4.0 / 6.0) * 0.01, kTol);
  EXPECT_NEAR(s.min, 0.01, kTol);
  EXPECT_NEAR(s.max, 0.03, kTol);
  EXPECT_NEAR((ate->gt_from_est.target_from_source.ToMatrix() -
               f.est_from_gt.Inverse().ToMatrix())
                  .norm(),
              0, kTol);
  EXPECT_EQ(ate->gt_from_est.scale, 1.0);
}

TEST(ComputeAte, ScaleOnlyWhenAsked) {
  const double s = 2.5;
  AteFixture f = MakeAteFixture(s);
  StatusOr<AteResult> rigid = ComputeAte(f.gt, f.est);
  ASSERT_TRUE(rigid.ok());
  EXPECT_GT(rigid->translation.rmse, 0.1);  // a scaled copy does not fit
  AteOptions options;
  options.estimate_scale = true;
  StatusOr<AteResult> sim = ComputeAte(f.gt, f.est, options);
  ASSERT_TRUE(sim.ok());
  // With q_k = p_k + n_k (centred), the best scale is c = sum p.q / sum q.q
  // in the ground-truth frame, so error_k = | |p_k| - c |q_k| |.
  const double p[3] = {1.0, 0.6, 0.3};
  const double d[3] = {0.01, 0.02, 0.03};
  double pq = 0, qq = 0;
  for (int k = 0; k < 3; ++k) {
    pq += 2 * p[k] * (p[k] + d[k]);
    qq += 2 * (p[k] + d[k]) * (p[k] + d[k]);
  }
  const double c = pq / qq;
  EXPECT_NEAR(sim->gt_from_est.scale, c / s, kTol);
  double sum_sq = 0;
  for (int k = 0; k < 3; ++k) {
    const double e = std::abs(p[k] - c * (p[k] + d[k]));
    EXPECT_NEAR(sim->errors[2 * k], e, kTol);
    sum_sq += 2 * e * e;
  }
  EXPECT_NEAR(sim->translation.rmse, std::sqrt(sum_sq / 6), kTol);
}

TEST(ComputeAte, CollinearTrajectoryStillAligns) {
  std::mt19937 rng(4);
  const Pose3d moved = testing::RandomPose(&rng, 2.0, 1.0);
  Trajectory gt, est;
  for (int k = 0; k < 10; ++k) {
    const Pose3d pose(Eigen::Quaterniond::Identity(), Vector3d(0.1 * k, 0, 1));
    gt.push_back(Stamped(k, pose));
    est.push_back(Stamped(k, moved * pose));
  }
  StatusOr<AteResult> ate = ComputeAte(gt, est);
  ASSERT_TRUE(ate.ok()) << ate.status().ToString();
  EXPECT_LT(ate->translation.max, 1e-12);
}

// A nearly straight path (a sweep: 1 m along x, 2 mm of wobble) estimated
// exactly up to a rigid move, its positions 0.2 mm noisy: the positions
// leave the rotation about the path barely observed, the views pin it.
TEST(ComputeAte, ViewAlignmentPinsTheRotationAboutAStraightPath) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 2e-4);
  const Pose3d moved = testing::RandomPose(&rng, 2.0, 1.0);
  Trajectory gt, est;
  for (int k = 0; k < 50; ++k) {
    const double x = 0.02 * k;
    const Pose3d pose(
        Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * x, Vector3d::UnitY())),
        Vector3d(x, 0.002 * std::sin(7.0 * x), 0.002 * std::cos(5.0 * x)));
    gt.push_back(Stamped(k, pose));
    Pose3d noisy = moved * pose;
    // One draw per statement: the order of a call's arguments is unspecified
    // (GCC and clang differ).
    for (int a = 0; a < 3; ++a) noisy.translation()[a] += noise(rng);
    est.push_back(Stamped(k, noisy));
  }
  StatusOr<AteResult> ate = ComputeAte(gt, est);
  ASSERT_TRUE(ate.ok()) << ate.status().ToString();
  const auto misalignment_deg = [&](const Similarity& gt_from_est) {
    const Eigen::Quaterniond error(gt_from_est.target_from_source.rotation() *
                                   moved.rotation());
    return Eigen::AngleAxisd(error).angle() * 180.0 / M_PI;
  };
  const double by_positions = misalignment_deg(ate->gt_from_est);
  const double by_views = misalignment_deg(ate->gt_from_est_views);
  std::cout << "misalignment: positions " << by_positions << " deg, views "
            << by_views << " deg\n";
  // Measured with this seed: 0.17 (GCC) or 0.09 (clang) deg by positions,
  // 0.0005 deg by views (testing::RandomPose draws in argument order too).
  EXPECT_GT(by_positions, 0.05);
  EXPECT_GT(by_positions, 20.0 * by_views);
  EXPECT_LT(by_views, 0.02);
  EXPECT_EQ(ate->gt_from_est_views.scale, 1.0);

  AteOptions bad;
  bad.view_depth_m = 0.0;
  EXPECT_EQ(ComputeAte(gt, est, bad).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(ComputeAte, NoOverlapIsADataError) {
  Trajectory gt = {Stamped(0, Pose3d()), Stamped(1, Pose3d())};
  Trajectory est = {Stamped(10, Pose3d()), Stamped(11, Pose3d())};
  StatusOr<AteResult> ate = ComputeAte(gt, est);
  ASSERT_FALSE(ate.ok());
  EXPECT_EQ(ate.status().code(), StatusCode::kDataError);
  EXPECT_NE(ate.status().message().find("no estimated pose has ground truth"),
            std::string::npos);
  AteOptions bad;
  bad.max_difference = -1;
  ate = ComputeAte(gt, gt, bad);
  ASSERT_FALSE(ate.ok());
  EXPECT_NE(ate.status().message().find("ate.max_difference = -1"),
            std::string::npos);
}

// GT translates along d with a constant orientation; est_k = T gt_k N_k with
// N_k = (Rz(theta_k), u_k) in the camera frame. For evaluate_rpe.py's
// E = (est_i^-1 est_j)(gt_j^-1 gt_i), with g = R0^T (p_j - p_i):
//   E = (Rz(theta_j - theta_i), Rz(theta_i)^T (g - Rz(theta_j) g + u_j - u_i))
struct RpeFixture {
  Trajectory gt, est;
  std::vector<double> theta;
  std::vector<Vector3d> u;
  Matrix3d r0;
  Vector3d d;
};

RpeFixture MakeRpeFixture(int n, bool noise) {
  RpeFixture f;
  std::mt19937 rng(23);
  const Pose3d moved = testing::RandomPose(&rng, 3.0, 2.0);
  f.r0 = testing::RandomPose(&rng).RotationMatrix();
  f.d = Vector3d(0.05, -0.02, 0.01);
  for (int k = 0; k < n; ++k) {
    const Pose3d gt_pose(f.r0, Vector3d(1, 2, 0.5) + k * f.d);
    f.theta.push_back(noise ? 0.002 * k * k - 0.01 * k : 0.0);
    f.u.push_back(noise ? Vector3d(0.001 * k * k, -0.002 * k, 0.0005 * (k % 3))
                        : Vector3d::Zero());
    const Pose3d n_k(Rz(f.theta[k]), f.u[k]);
    f.gt.push_back(Stamped(0.1 * k, gt_pose));
    f.est.push_back(Stamped(0.1 * k, moved * gt_pose * n_k));
  }
  return f;
}

void ExpectedRpe(const RpeFixture& f, int i, int j, double* trans,
                 double* rot_deg) {
  const Vector3d g = f.r0.transpose() * (double(j - i) * f.d);
  const Vector3d t = g - Rz(f.theta[j]) * g + f.u[j] - f.u[i];
  *trans = t.norm();  // Rz(theta_i)^T does not change the norm
  *rot_deg = std::abs(f.theta[j] - f.theta[i]) * 180.0 / M_PI;
}

TEST(ComputeRpe, OneFrameDeltaHandComputed) {
  const int n = 8;
  const RpeFixture f = MakeRpeFixture(n, true);
  RpeOptions options;
  options.delta = 1;
  options.unit = RpeUnit::kFrames;
  StatusOr<RpeResult> rpe = ComputeRpe(f.gt, f.est, options);
  ASSERT_TRUE(rpe.ok()) << rpe.status().ToString();
  // evaluate_rpe.py drops the pair whose j is the last frame.
  ASSERT_EQ(rpe->pairs.size(), size_t(n - 2));
  std::vector<double> trans, rot;
  for (int i = 0; i < n - 2; ++i) {
    const RpePair& pair = rpe->pairs[i];
    EXPECT_EQ(pair.est_i, size_t(i));
    EXPECT_EQ(pair.est_j, size_t(i + 1));
    EXPECT_EQ(pair.gt_i, size_t(i));
    EXPECT_EQ(pair.gt_j, size_t(i + 1));
    double t, r;
    ExpectedRpe(f, i, i + 1, &t, &r);
    EXPECT_NEAR(pair.translation_error, t, kTol) << i;
    EXPECT_NEAR(pair.rotation_error * 180 / M_PI, r, kTol) << i;
    trans.push_back(t);
    rot.push_back(r);
  }
  double t_sq = 0, t_sum = 0, r_sq = 0, r_sum = 0;
  for (size_t k = 0; k < trans.size(); ++k) {
    t_sq += trans[k] * trans[k];
    t_sum += trans[k];
    r_sq += rot[k] * rot[k];
    r_sum += rot[k];
  }
  const double m = trans.size();
  EXPECT_NEAR(rpe->translation.rmse, std::sqrt(t_sq / m), kTol);
  EXPECT_NEAR(rpe->translation.mean, t_sum / m, kTol);
  EXPECT_NEAR(rpe->rotation.rmse, std::sqrt(r_sq / m), kTol);
  EXPECT_NEAR(rpe->rotation.mean, r_sum / m, kTol);
}

TEST(ComputeRpe, OneSecondDeltaPairsTenFramesApart) {
  const int n = 25;  // 0.1 s apart
  const RpeFixture f = MakeRpeFixture(n, true);
  StatusOr<RpeResult> rpe = ComputeRpe(f.gt, f.est);  // 1 s
  ASSERT_TRUE(rpe.ok()) << rpe.status().ToString();
  ASSERT_EQ(rpe->pairs.size(), 14u);  // i = 0..13; i = 14 reaches the last
  for (size_t k = 0; k < rpe->pairs.size(); ++k) {
    EXPECT_EQ(rpe->pairs[k].est_j, rpe->pairs[k].est_i + 10);
    double t, r;
    ExpectedRpe(f, k, k + 10, &t, &r);
    EXPECT_NEAR(rpe->pairs[k].translation_error, t, kTol);
    EXPECT_NEAR(rpe->pairs[k].rotation_error * 180 / M_PI, r, kTol);
  }
}

TEST(ComputeRpe, MetreRadianAndAllPairsOnARigidCopyAreZero) {
  const int n = 12;
  const RpeFixture f = MakeRpeFixture(n, false);
  RpeOptions options;
  options.unit = RpeUnit::kMetres;
  options.delta = 3 * f.d.norm();
  StatusOr<RpeResult> rpe = ComputeRpe(f.gt, f.est, options);
  ASSERT_TRUE(rpe.ok()) << rpe.status().ToString();
  ASSERT_EQ(rpe->pairs.size(), size_t(n - 4));
  EXPECT_EQ(rpe->pairs[0].est_j, 3u);
  EXPECT_LT(rpe->translation.max, 1e-12);
  EXPECT_LT(rpe->rotation.max, 1e-9);

  // A rotating trajectory, delta in radians.
  Trajectory gt, est;
  std::mt19937 rng(9);
  const Pose3d moved = testing::RandomPose(&rng);
  for (int k = 0; k < n; ++k) {
    const Pose3d pose(Rz(0.1 * k), Vector3d(0.01 * k, 0, 0));
    gt.push_back(Stamped(k, pose));
    est.push_back(Stamped(k, moved * pose));
  }
  options.unit = RpeUnit::kRadians;
  options.delta = 0.2;
  rpe = ComputeRpe(gt, est, options);
  ASSERT_TRUE(rpe.ok()) << rpe.status().ToString();
  EXPECT_EQ(rpe->pairs[0].est_j, 2u);
  EXPECT_LT(rpe->rotation.max, 1e-9);

  options.all_pairs = true;
  rpe = ComputeRpe(gt, est, options);
  ASSERT_TRUE(rpe.ok());
  EXPECT_EQ(rpe->pairs.size(), size_t(n * n));
  EXPECT_LT(rpe->translation.max, 1e-12);
}

TEST(ComputeRpe, ScaleMultipliesEstimatedMotion) {
  const RpeFixture f = MakeRpeFixture(6, false);
  Trajectory est = f.est;
  for (StampedPose& pose : est) pose.world_from_cam.translation() *= 2.0;
  RpeOptions options;
  options.unit = RpeUnit::kFrames;
  StatusOr<RpeResult> unscaled = ComputeRpe(f.gt, est, options);
  ASSERT_TRUE(unscaled.ok());
  EXPECT_NEAR(unscaled->translation.mean, f.d.norm(), kTol);
  options.scale = 0.5;
  StatusOr<RpeResult> scaled = ComputeRpe(f.gt, est, options);
  ASSERT_TRUE(scaled.ok());
  EXPECT_LT(scaled->translation.max, 1e-12);
}

TEST(ComputeRpe, SkipsGroundTruthTooFarInTimeAndReportsErrors) {
  RpeFixture f = MakeRpeFixture(10, false);
  // GT at 0, 0.1, 0.2, 0.8, 0.9 s (median interval 0.1 s, so at most 0.2 s
  // from an estimated frame); estimates at 0.04 + 0.1 k s. Est 4 (0.44 s) and
  // est 5 (0.54 s) are 0.24 s and 0.26 s from the nearest GT: skipped.
  f.gt.erase(f.gt.begin() + 3, f.gt.begin() + 8);
  for (StampedPose& pose : f.est) pose.timestamp += 0.04;
  RpeOptions options;
  options.unit = RpeUnit::kFrames;
  StatusOr<RpeResult> rpe = ComputeRpe(f.gt, f.est, options);
  ASSERT_TRUE(rpe.ok()) << rpe.status().ToString();
  for (const RpePair& pair : rpe->pairs) {
    EXPECT_NE(pair.est_i, 4u);
    EXPECT_NE(pair.est_j, 4u);
    EXPECT_NE(pair.est_i, 5u);
    EXPECT_NE(pair.est_j, 5u);
  }
  EXPECT_EQ(rpe->pairs.size(), 5u);  // 8 pairs minus (3,4), (4,5), (5,6)

  Trajectory far = {Stamped(100, Pose3d()), Stamped(101, Pose3d())};
  rpe = ComputeRpe(f.gt, far, options);
  ASSERT_FALSE(rpe.ok());
  EXPECT_EQ(rpe.status().code(), StatusCode::kDataError);

  Trajectory short_est(f.est.begin(), f.est.begin() + 3);
  rpe = ComputeRpe(f.gt, short_est);  // 1 s delta on 0.2 s of data
  ASSERT_FALSE(rpe.ok());
  EXPECT_NE(rpe.status().message().find("frame pair"), std::string::npos)
      << rpe.status().message();
}

TEST(RpeUnit, ParsesNames) {
  RpeUnit unit;
  ASSERT_TRUE(ParseRpeUnit("rad", &unit));
  EXPECT_EQ(unit, RpeUnit::kRadians);
  ASSERT_TRUE(ParseRpeUnit("f", &unit));
  EXPECT_EQ(RpeUnitName(unit), "f");
  EXPECT_FALSE(ParseRpeUnit("km", &unit));
}

}  // namespace
}  // namespace bundle
