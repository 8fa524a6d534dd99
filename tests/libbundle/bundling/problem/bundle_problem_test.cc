#include "libbundle/bundling/problem/bundle_problem.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "residuals/photometric_residual.h"
#include "residuals/point_to_plane_residual.h"
#include "residuals/sparse_keypoint_residual.h"
#include "solvers/nlls_evaluator.h"
#include "solvers/solver.h"
#include "tests/testing/synthetic_bundle.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

testing::SyntheticBundle SmallDenseBundle() {
  testing::SyntheticBundleOptions synth;
  synth.num_poses = 4;
  synth.points_per_pair = 5;
  synth.dense = true;
  synth.dense_width = 20;
  synth.dense_height = 15;
  synth.outlier_fraction = 0.2;
  return testing::MakeSyntheticBundle(synth);
}

// A frame recorded with 30 % less exposure: the colour cost at the true
// poses jumps; the estimated pair gains undo it (j's values scaled by the
// ratio of i's to j's) and bring the cost back near the unchanged one.
TEST(BundleProblem, ColorGainsUndoAnExposureChange) {
  testing::SyntheticBundleOptions synth;
  synth.num_poses = 4;
  synth.points_per_pair = 6;
  synth.dense = true;
  synth.init_rotation_noise = 0.0;
  synth.init_translation_noise = 0.0;
  testing::SyntheticBundle bundle = testing::MakeSyntheticBundle(synth);
  BundleTermOptions& terms = bundle.problem.terms();
  terms.sparse_weight = 0.0;
  terms.depth_weight = 0.0;
  terms.color_weight = 1.0;
  // Intensities: the gradient magnitude's ratio between two views of the
  // same surface is not 1 even at the same exposure (0.82 to 1.22 here).
  terms.dense.photometric_signal = PhotometricSignal::kIntensity;
  auto color_cost = [&] {
    const NllsProblem problem = bundle.problem.BuildNllsProblem();
    double cost = 0.0;
    EXPECT_TRUE(NllsEvaluator(&problem, 1).Cost(&cost));
    return cost;
  };
  bundle.problem.EstimateColorGains();
  const double recorded = color_cost();
  for (const DensePair& pair : bundle.problem.dense_pairs()) {
    EXPECT_NEAR(pair.color_gain, 1.0, 0.02);
  }
  DenseFrame& darker = bundle.problem.dense_frames()[1];
  for (float& v : darker.intensity) v *= 0.7f;
  for (float& v : darker.gradient_u) v *= 0.7f;
  for (float& v : darker.gradient_v) v *= 0.7f;
  for (DensePair& pair : bundle.problem.dense_pairs()) pair.color_gain = 1.0;
  const double uncompensated = color_cost();
  bundle.problem.EstimateColorGains();
  const double compensated = color_cost();
  int pairs_with_frame_1 = 0;
  for (const DensePair& pair : bundle.problem.dense_pairs()) {
    if (pair.frame_j == 1) {
      EXPECT_NEAR(pair.color_gain, 1.0 / 0.7, 0.04);
      ++pairs_with_frame_1;
    } else if (pair.frame_i == 1) {
      EXPECT_NEAR(pair.color_gain, 0.7, 0.02);
      ++pairs_with_frame_1;
    }
  }
  EXPECT_GE(pairs_with_frame_1, 1);
  std::printf(
      "colour cost: recorded %.4g, 30%% darker frame %.4g, "
      "with gains %.4g\n",
      recorded, uncompensated, compensated);
  EXPECT_GT(uncompensated, 3.0 * recorded);
  EXPECT_LT(compensated, 1.5 * recorded);
}

// Normalised terms: the cost is each term's weighted mean, so repeating
// every correspondence and dense pair leaves it unchanged; per-row weights
// double it.
TEST(BundleProblem, NormalizedTermsDoNotDependOnTheResidualCount) {
  testing::SyntheticBundle bundle = SmallDenseBundle();
  BundleProblem& once = bundle.problem;
  once.terms().color_weight = 0.25;
  BundleProblem twice = once;
  const std::vector<SparseCorrespondence> sparse = twice.sparse();
  twice.sparse().insert(twice.sparse().end(), sparse.begin(), sparse.end());
  const std::vector<DensePair> pairs = twice.dense_pairs();
  twice.dense_pairs().insert(twice.dense_pairs().end(), pairs.begin(),
                             pairs.end());
  BundleProblem::Linearization a;
  BundleProblem::Linearization b;
  ASSERT_TRUE(once.Linearize(1, &a));
  ASSERT_TRUE(twice.Linearize(1, &b));
  ASSERT_GT(a.cost, 0.0);
  EXPECT_NEAR(b.cost, 2.0 * a.cost, 1e-9 * a.cost);
  once.terms().normalize_terms = true;
  twice.terms().normalize_terms = true;
  ASSERT_TRUE(once.Linearize(1, &a));
  ASSERT_TRUE(twice.Linearize(1, &b));
  EXPECT_NEAR(b.cost, a.cost, 1e-9 * a.cost);
}

// Noise-aware sparse residuals: the same minimiser at the truth (zero
// residual), a cost in standard deviations elsewhere.
TEST(BundleProblem, NoiseAwareSparseCostIsWhitened) {
  testing::SyntheticBundle bundle = SmallDenseBundle();
  BundleProblem& problem = bundle.problem;
  problem.dense_pairs().clear();
  BundleProblem::Linearization plain;
  ASSERT_TRUE(problem.Linearize(1, &plain));
  problem.terms().sparse_noise_aware = true;
  BundleProblem::Linearization whitened;
  ASSERT_TRUE(problem.Linearize(1, &whitened));
  // Millimetre errors become errors of about one sigma: larger costs.
  EXPECT_GT(whitened.cost, 10.0 * plain.cost);
  const Status status = problem.CheckConsistency();
  EXPECT_TRUE(status.ok()) << status.ToString();
  problem.terms().sparse_noise.min_sigma = -1.0;
  EXPECT_FALSE(problem.CheckConsistency().ok());
}

// Known noise on each term at the true poses: the estimated sigmas recover
// it. Sparse: both keypoints off by N(0, s) per coordinate, so each row of
// the world-frame difference has sigma s * sqrt(2); a tenth of the
// correspondences 0.3 m off (150 sigma) moves the estimate by about 13 %
// (the median of the inliers' 0.56 quantile), their RMS by about 20 times.
TEST(BundleProblem, TermSigmasRecoverInjectedSparseNoise) {
  testing::SyntheticBundleOptions synth;
  synth.points_per_pair = 100;
  synth.noise = 0.002;
  synth.init_rotation_noise = 0.0;
  synth.init_translation_noise = 0.0;
  const testing::SyntheticBundle clean = testing::MakeSyntheticBundle(synth);
  const TermSigmas sigmas = clean.problem.EstimateTermSigmas();
  EXPECT_EQ(sigmas.sparse_rows,
            3 * static_cast<int64_t>(clean.problem.sparse().size()));
  EXPECT_NEAR(sigmas.sparse, std::sqrt(2.0) * synth.noise,
              0.03 * std::sqrt(2.0) * synth.noise);
  EXPECT_EQ(sigmas.depth_rows, 0);
  EXPECT_EQ(sigmas.depth, 0.0);
  EXPECT_EQ(sigmas.color_rows, 0);

  synth.outlier_fraction = 0.1;
  const testing::SyntheticBundle outliers = testing::MakeSyntheticBundle(synth);
  const TermSigmas robust = outliers.problem.EstimateTermSigmas();
  EXPECT_LT(robust.sparse, 1.2 * std::sqrt(2.0) * synth.noise);
  EXPECT_GT(robust.sparse_rms, 10.0 * std::sqrt(2.0) * synth.noise);
  EXPECT_GT(robust.sparse, sigmas.sparse);
}

// Dense: frame j is frame i (same pose, same image) with N(0, 3 mm) along
// the normal of i added to each point and N(0, 0.02) to each intensity, so
// every depth row is that 3 mm draw and every colour row the intensity
// draw; pixels whose ray is too oblique to the surface for the depth draw
// have no depth in j. The sigmas recover both; pixels without depth give
// no rows.
TEST(BundleProblem, TermSigmasRecoverInjectedDenseNoise) {
  testing::SyntheticBundleOptions synth;
  synth.num_poses = 2;
  synth.dense = true;
  synth.init_rotation_noise = 0.0;
  synth.init_translation_noise = 0.0;
  const testing::SyntheticBundle scene = testing::MakeSyntheticBundle(synth);
  const DenseFrame& frame_i = scene.problem.dense_frames()[0];
  DenseFrame frame_j = frame_i;
  const double depth_sigma = 0.003;
  const double color_sigma = 0.02;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  int num_depth = 0;
  for (int k = 0; k < frame_j.NumPixels(); ++k) {
    if (!frame_i.HasValidPoint(k)) continue;
    const int u = k % frame_j.width;
    const int v = k / frame_j.width;
    // The residual n_i . (p_j - p_i) moves by this per metre of depth.
    const double along_normal =
        frame_i.NormalInCam(k).dot(frame_i.camera.Unproject<double>(u, v, 1.0));
    if (std::abs(along_normal) < 0.3) {
      frame_j.depth[k] = 0.0f;
      continue;
    }
    frame_j.depth[k] +=
        static_cast<float>(depth_sigma * normal(rng) / along_normal);
    frame_j.intensity[k] += static_cast<float>(color_sigma * normal(rng));
    ++num_depth;
  }
  BundleProblem problem({scene.truth[0], scene.truth[0]});
  problem.dense_frames() = {frame_i, frame_j};
  problem.dense_pairs().push_back({0, 1});
  problem.terms().sparse_weight = 0.0;
  problem.terms().depth_weight = 1.0;
  problem.terms().color_weight = 1.0;
  problem.terms().dense.photometric_signal = PhotometricSignal::kIntensity;
  ASSERT_TRUE(problem.CheckConsistency().ok());
  const TermSigmas sigmas = problem.EstimateTermSigmas();
  std::printf("rows: depth %lld of %d noisy pixels, colour %lld\n",
              static_cast<long long>(sigmas.depth_rows), num_depth,
              static_cast<long long>(sigmas.color_rows));
  EXPECT_GT(sigmas.depth_rows, num_depth / 2);
  EXPECT_LE(sigmas.depth_rows, num_depth);
  EXPECT_GT(sigmas.color_rows, num_depth / 2);
  EXPECT_NEAR(sigmas.depth, depth_sigma, 0.05 * depth_sigma);
  EXPECT_NEAR(sigmas.color, color_sigma, 0.05 * color_sigma);
  // Gaussian rows: the RMS is the same sigma.
  EXPECT_NEAR(sigmas.depth_rms, depth_sigma, 0.05 * depth_sigma);
  EXPECT_NEAR(sigmas.color_rms, color_sigma, 0.05 * color_sigma);
  EXPECT_EQ(sigmas.sparse_rows, 0);
}

TEST(BundleProblem, GradientMatchesNumericDifferencesAndIsDeterministic) {
  testing::SyntheticBundleOptions synth;
  synth.num_poses = 5;
  synth.points_per_pair = 10;
  synth.outlier_fraction = 0.3;
  testing::SyntheticBundle bundle = testing::MakeSyntheticBundle(synth);
  bundle.problem.terms().sparse_loss = {LossType::kCauchy, 0.05};
  NllsProblem problem = bundle.problem.BuildNllsProblem();
  const NllsEvaluator evaluator(&problem, 2);
  double cost = 0;
  Eigen::VectorXd gradient;
  BlockSparseSymmetricMatrix H = evaluator.CreateHessian();
  ASSERT_TRUE(evaluator.Linearize(&cost, &gradient, &H, false, nullptr));
  ASSERT_EQ(gradient.size(), 6 * 4);  // pose 0 constant
  const std::vector<double> state = evaluator.GetState();
  for (int k = 0; k < gradient.size(); ++k) {
    const double h = 1e-6;
    Eigen::VectorXd delta = Eigen::VectorXd::Zero(gradient.size());
    double plus = 0;
    double minus = 0;
    delta[k] = h;
    evaluator.SetStatePlus(state, delta);
    ASSERT_TRUE(evaluator.Cost(&plus));
    delta[k] = -h;
    evaluator.SetStatePlus(state, delta);
    ASSERT_TRUE(evaluator.Cost(&minus));
    EXPECT_NEAR(gradient[k], (plus - minus) / (2 * h),
                1e-5 * (1 + std::abs(gradient[k])))
        << k;
  }
  evaluator.SetState(state);
  // H is symmetric positive semi-definite and the same with 1 thread.
  const NllsEvaluator serial(&problem, 1);
  double cost1 = 0;
  Eigen::VectorXd gradient1;
  BlockSparseSymmetricMatrix H1 = serial.CreateHessian();
  ASSERT_TRUE(serial.Linearize(&cost1, &gradient1, &H1, false, nullptr));
  EXPECT_EQ(cost, cost1);
  EXPECT_EQ(gradient, gradient1);
  EXPECT_EQ(H.values(), H1.values());
  const Eigen::MatrixXd dense = H.ToDense();
  EXPECT_LT((dense - dense.transpose()).norm(), 1e-12);
}

// One residual block per dense pixel, as BuildNllsProblem made them before
// the dense pairs became one block each: the reference the per-pair blocks
// must reproduce.
template <typename Analytic>
class PerPixelTerm final : public ResidualTerm {
 public:
  explicit PerPixelTerm(Analytic analytic) : analytic_(std::move(analytic)) {}
  int NumResiduals() const override { return Analytic::kNumResiduals; }
  bool Evaluate(const double* const* parameters, double* residuals,
                double* const* jacobians) const override {
    return analytic_.Evaluate(parameters[0], parameters[1], residuals,
                              jacobians != nullptr ? jacobians[0] : nullptr,
                              jacobians != nullptr ? jacobians[1] : nullptr);
  }

 private:
  const Analytic analytic_;
};

NllsProblem BuildPerPixelProblem(const BundleProblem& bundle,
                                 std::vector<std::array<double, 7>>* poses) {
  NllsProblem problem;
  auto manifold = std::make_shared<PoseManifold>();
  poses->resize(bundle.NumPoses());
  for (int i = 0; i < bundle.NumPoses(); ++i) {
    bundle.pose(i).ToParameters((*poses)[i].data());
    problem.AddParameterBlock((*poses)[i].data(), 7, manifold);
    if (bundle.IsConstant(i)) problem.SetParameterBlockConstant(i);
  }
  const BundleTermOptions& terms = bundle.terms();
  for (const SparseCorrespondence& c : bundle.sparse()) {
    problem.AddResidualBlock(
        std::make_unique<PerPixelTerm<SparseKeypointResidualAnalytic>>(
            SparseKeypointResidualAnalytic(c.point_in_cam_i, c.point_in_cam_j)),
        {c.frame_i, c.frame_j}, terms.sparse_weight, terms.sparse_loss);
  }
  for (const DensePair& pair : bundle.dense_pairs()) {
    const DenseFrame* frame_i = &bundle.dense_frames()[pair.frame_i];
    const DenseFrame* frame_j = &bundle.dense_frames()[pair.frame_j];
    std::vector<int> color_pixels;
    for (int pixel = 0; pixel < frame_j->NumPixels();
         pixel += terms.dense_pixel_stride) {
      if (!frame_j->HasValidDepth(pixel)) continue;
      if (terms.depth_weight > 0.0 && frame_j->HasValidNormal(pixel)) {
        problem.AddResidualBlock(
            std::make_unique<PerPixelTerm<PointToPlaneResidualAnalytic>>(
                PointToPlaneResidualAnalytic(frame_i, frame_j, pixel,
                                             terms.dense)),
            {pair.frame_i, pair.frame_j}, terms.depth_weight, terms.depth_loss);
      }
      if (terms.color_weight > 0.0 &&
          internal::OnSmoothSurface(*frame_j, pixel) &&
          std::isfinite(frame_j->gradient_u[pixel]) &&
          std::isfinite(frame_j->gradient_v[pixel])) {
        color_pixels.push_back(pixel);
      }
    }
    for (const int pixel : color_pixels) {
      problem.AddResidualBlock(
          std::make_unique<PerPixelTerm<PhotometricResidualAnalytic>>(
              PhotometricResidualAnalytic(frame_i, frame_j, pixel, terms.dense,
                                          pair.color_gain)),
          {pair.frame_i, pair.frame_j}, terms.color_weight, terms.color_loss);
    }
  }
  return problem;
}

struct Evaluated {
  double cost = 0.0;
  Eigen::VectorXd gradient;
  Eigen::MatrixXd H;
  Eigen::VectorXd H_diagonal_blocks_times_x;  // diagonal_only H times x
  Eigen::VectorXd jtj_x;                      // matrix-free J^T J x
};

Evaluated EvaluateAll(const NllsProblem& problem, const Eigen::VectorXd& x) {
  const NllsEvaluator evaluator(&problem, 2);
  Evaluated out;
  BlockSparseSymmetricMatrix H = evaluator.CreateHessian();
  EXPECT_TRUE(
      evaluator.Linearize(&out.cost, &out.gradient, &H, false, nullptr));
  out.H = H.ToDense();
  BlockSparseSymmetricMatrix D = evaluator.CreateHessian();
  WeightedJacobian jacobian;
  double cost = 0.0;
  Eigen::VectorXd gradient;
  EXPECT_TRUE(evaluator.Linearize(&cost, &gradient, &D, true, &jacobian));
  EXPECT_EQ(cost, out.cost);
  out.H_diagonal_blocks_times_x = D.ToDense() * x;
  out.jtj_x.resize(x.size());
  evaluator.MultiplyJtJ(jacobian, x.data(), out.jtj_x.data());
  double cost_only = 0.0;
  EXPECT_TRUE(evaluator.Cost(&cost_only));
  EXPECT_NEAR(cost_only, out.cost, 1e-13 * out.cost);
  return out;
}

double RelativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1e-300, b.norm());
}

// The per-pair dense blocks (one block, loss per pixel row) give the cost,
// gradient, normal equations, block diagonal and matrix-free product of one
// block per pixel, to rounding, for every robust loss, both dense terms and
// pixel strides 1 and 2; and they are the only dense blocks.
TEST(BundleProblem, DensePairBlocksEqualOneBlockPerPixel) {
  testing::SyntheticBundleOptions synth;
  synth.num_poses = 5;
  synth.points_per_pair = 6;
  synth.dense = true;
  synth.outlier_fraction = 0.2;
  synth.init_rotation_noise = 0.01;
  synth.init_translation_noise = 0.02;
  synth.seed = 17;
  const std::vector<RobustLoss> losses = {{LossType::kL2, 1.0},
                                          {LossType::kHuber, 0.005},
                                          {LossType::kCauchy, 0.005},
                                          {LossType::kTukey, 0.02}};
  std::mt19937 rng(5);
  for (const RobustLoss& loss : losses) {
    for (int stride : {1, 2}) {
      SCOPED_TRACE(std::string(LossTypeName(loss.type)) + " stride " +
                   std::to_string(stride));
      testing::SyntheticBundle bundle = testing::MakeSyntheticBundle(synth);
      BundleTermOptions& terms = bundle.problem.terms();
      terms.depth_loss = loss;
      terms.color_loss = {loss.type, loss.scale * 4.0};
      terms.sparse_loss = loss;
      terms.color_weight = 0.3;
      terms.dense_pixel_stride = stride;
      bundle.problem.EstimateColorGains();
      const NllsProblem pairs = bundle.problem.BuildNllsProblem();
      std::vector<std::array<double, 7>> pixel_poses;
      const NllsProblem pixels =
          BuildPerPixelProblem(bundle.problem, &pixel_poses);
      ASSERT_EQ(pairs.NumResiduals(), pixels.NumResiduals());
      EXPECT_LE(pairs.NumResidualBlocks(),
                static_cast<int>(bundle.problem.sparse().size() +
                                 2 * bundle.problem.dense_pairs().size()));
      EXPECT_GT(pixels.NumResidualBlocks(), 10 * pairs.NumResidualBlocks());
      const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(
          6 * (bundle.problem.NumPoses() - 1),
          [&]() { return std::uniform_real_distribution<>(-1, 1)(rng); });
      const Evaluated a = EvaluateAll(pairs, x);
      const Evaluated b = EvaluateAll(pixels, x);
      // The robust branches are exercised: some residuals beyond the scale.
      ASSERT_GT(b.cost, 0.0);
      EXPECT_NEAR(a.cost, b.cost, 1e-12 * b.cost);
      EXPECT_LT(RelativeDifference(a.gradient, b.gradient), 1e-12);
      EXPECT_LT(RelativeDifference(a.H, b.H), 1e-12);
      EXPECT_LT(RelativeDifference(a.H_diagonal_blocks_times_x,
                                   b.H_diagonal_blocks_times_x),
                1e-12);
      EXPECT_LT(RelativeDifference(a.jtj_x, b.jtj_x), 1e-12);
      // Matrix-free J^T J x is H x.
      EXPECT_LT(RelativeDifference(a.jtj_x, a.H * x), 1e-12);
    }
  }
}

// The robust losses change the per-pair cost (the loss acts per pixel row,
// not on the pair's summed squares): Huber's cost is below L2's where some
// pixels are beyond the scale, and equals the per-pixel sum by hand.
TEST(BundleProblem, DensePairLossActsPerPixel) {
  testing::SyntheticBundle bundle = SmallDenseBundle();
  bundle.problem.sparse().clear();
  bundle.problem.terms().color_weight = 0.0;
  BundleProblem::Linearization l2;
  ASSERT_TRUE(bundle.problem.Linearize(1, &l2));
  bundle.problem.terms().depth_loss = {LossType::kHuber, 0.002};
  BundleProblem::Linearization huber;
  ASSERT_TRUE(bundle.problem.Linearize(1, &huber));
  EXPECT_LT(huber.cost, l2.cost);
  // By hand: 0.5 sum_pixels rho(r^2) from the per-pixel residuals.
  std::vector<std::array<double, 7>> poses;
  const NllsProblem pixels = BuildPerPixelProblem(bundle.problem, &poses);
  double expected = 0.0;
  for (int k = 0; k < pixels.NumResidualBlocks(); ++k) {
    const auto& block = pixels.residual_block(k);
    const double* parameters[2] = {
        pixels.parameter_block(block.blocks[0]).values,
        pixels.parameter_block(block.blocks[1]).values};
    double r = 0.0;
    ASSERT_TRUE(block.term->Evaluate(parameters, &r, nullptr));
    double rho[3];
    block.loss.Evaluate(r * r, rho);
    expected += 0.5 * block.weight * rho[0];
  }
  EXPECT_NEAR(huber.cost, expected, 1e-12 * expected);
  EXPECT_EQ(huber.normal_equations.num_block_rows(),
            bundle.problem.NumPoses() - 1);
}

// The Ceres backend gives each dense pixel its own block and loss: its
// initial cost is the evaluator's, with a robust loss and a weight.
TEST(BundleProblem, CeresSeesTheSamePerPixelCost) {
  testing::SyntheticBundle bundle = SmallDenseBundle();
  bundle.problem.terms().depth_loss = {LossType::kCauchy, 0.003};
  bundle.problem.terms().color_loss = {LossType::kHuber, 0.01};
  bundle.problem.terms().depth_weight = 0.7;
  BundleProblem::Linearization expected;
  ASSERT_TRUE(bundle.problem.Linearize(1, &expected));
  NllsProblem problem = bundle.problem.BuildNllsProblem();
  SolverOptions options;
  options.type = SolverType::kCeres;
  options.max_iterations = 1;
  options.num_threads = 1;
  const SolverSummary summary = Solve(options, &problem);
  ASSERT_NE(summary.termination, TerminationType::kFailure)
      << summary.BriefReport();
  EXPECT_NEAR(summary.initial_cost, expected.cost, 1e-10 * expected.cost);
}

// Frozen at the current poses, the dense association gives the live cost
// there; the frozen energy is smooth, so its gradient matches central
// differences at every coordinate with a step that would switch live
// associations; and the association of a problem moved far changes.
TEST(BundleProblem, FrozenAssociationIsTheLiveCostWhereFrozenAndSmooth) {
  testing::SyntheticBundleOptions synth;
  synth.num_poses = 5;
  synth.points_per_pair = 6;
  synth.dense = true;
  synth.init_rotation_noise = 0.01;
  synth.init_translation_noise = 0.02;
  synth.seed = 3;
  testing::SyntheticBundle bundle = testing::MakeSyntheticBundle(synth);
  bundle.problem.terms().color_weight = 0.3;
  const BundleProblem::DenseAssociations association =
      bundle.problem.AssociateDense();
  ASSERT_GE(association.size(), 2u * bundle.problem.dense_pairs().size() - 1);
  NllsProblem live = bundle.problem.BuildNllsProblem();
  NllsProblem frozen = bundle.problem.BuildNllsProblem(&association);
  ASSERT_EQ(live.NumResiduals(), frozen.NumResiduals());
  const NllsEvaluator live_evaluator(&live, 2);
  const NllsEvaluator frozen_evaluator(&frozen, 2);
  double live_cost = 0.0;
  double frozen_cost = 0.0;
  ASSERT_TRUE(live_evaluator.Cost(&live_cost));
  ASSERT_TRUE(frozen_evaluator.Cost(&frozen_cost));
  EXPECT_NEAR(frozen_cost, live_cost, 1e-14 * live_cost);
  double cost = 0.0;
  Eigen::VectorXd gradient;
  ASSERT_TRUE(
      frozen_evaluator.Linearize(&cost, &gradient, nullptr, false, nullptr));
  const std::vector<double> state = frozen_evaluator.GetState();
  for (int k = 0; k < gradient.size(); ++k) {
    const double h = 3e-5;
    Eigen::VectorXd delta = Eigen::VectorXd::Zero(gradient.size());
    double plus = 0;
    double minus = 0;
    delta[k] = h;
    frozen_evaluator.SetStatePlus(state, delta);
    ASSERT_TRUE(frozen_evaluator.Cost(&plus));
    delta[k] = -h;
    frozen_evaluator.SetStatePlus(state, delta);
    ASSERT_TRUE(frozen_evaluator.Cost(&minus));
    EXPECT_NEAR(gradient[k], (plus - minus) / (2 * h),
                1e-6 * (1 + std::abs(gradient[k])))
        << k;
  }
  frozen_evaluator.SetState(state);
  EXPECT_EQ(
      CountAssociationChanges(association, bundle.problem.AssociateDense()), 0);
  bundle.problem.SetPose(
      2, bundle.truth[2] *
             Pose3d::Exp((Vector6d() << 0.02, 0, 0, 0.03, 0, 0).finished()));
  EXPECT_GT(
      CountAssociationChanges(association, bundle.problem.AssociateDense()), 0);
}

// The factored dense path (the assembled normal equations) is the same for
// 1, 2 and 3 threads, to the bit, and Ceres refuses a frozen problem.
TEST(BundleProblem, DenseLinearizationIsDeterministicForAnyThreadCount) {
  testing::SyntheticBundleOptions synth;
  synth.num_poses = 12;
  synth.dense = true;
  synth.seed = 4;
  testing::SyntheticBundle bundle = testing::MakeSyntheticBundle(synth);
  bundle.problem.terms().depth_loss = {LossType::kCauchy, 0.01};
  const NllsProblem problem = bundle.problem.BuildNllsProblem();
  std::vector<std::vector<double>> hessians;
  std::vector<Eigen::VectorXd> gradients;
  std::vector<double> costs;
  for (int threads : {1, 2, 3}) {
    const NllsEvaluator evaluator(&problem, threads);
    BlockSparseSymmetricMatrix H = evaluator.CreateHessian();
    double cost = 0.0;
    Eigen::VectorXd gradient;
    ASSERT_TRUE(evaluator.Linearize(&cost, &gradient, &H, false, nullptr));
    hessians.push_back(H.values());
    gradients.push_back(gradient);
    costs.push_back(cost);
  }
  for (int k = 1; k < 3; ++k) {
    EXPECT_EQ(costs[k], costs[0]);
    EXPECT_EQ(gradients[k], gradients[0]);
    EXPECT_EQ(hessians[k], hessians[0]);
  }
  const BundleProblem::DenseAssociations association =
      bundle.problem.AssociateDense();
  NllsProblem frozen = bundle.problem.BuildNllsProblem(&association);
  SolverOptions ceres;
  ceres.type = SolverType::kCeres;
  EXPECT_EQ(Solve(ceres, &frozen).termination, TerminationType::kFailure);
}

}  // namespace
}  // namespace bundle
