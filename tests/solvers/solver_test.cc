#include "solvers/solver.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include <gtest/gtest.h>

#include "libbundle/bundling/problem/bundle_problem.h"
#include "tests/testing/synthetic_bundle.h"

namespace bundle {
namespace {

using testing::MakeSyntheticBundle;
using testing::MaxPositionError;
using testing::MaxRotationError;
using testing::SyntheticBundleOptions;

struct NamedOptions {
  std::string name;
  SolverOptions options;
};

std::vector<NamedOptions> AllSolvers() {
  std::vector<NamedOptions> all;
  auto add = [&](const std::string& name, SolverType type,
                 LinearSolverType linear, bool matrix_free = false) {
    SolverOptions o;
    o.type = type;
    o.linear = linear;
    o.pcg_matrix_free = matrix_free;
    o.max_iterations =
        type == SolverType::kLbfgs || type == SolverType::kGradientDescent
            ? 3000
            : 30;
    o.pcg_max_iterations = 500;
    o.pcg_relative_tolerance = 1e-10;
    o.function_tolerance = 1e-14;
    o.parameter_tolerance = 1e-12;
    o.ceres_linear_solver = CeresLinearSolver::kSparseNormalCholesky;
    o.num_threads = 1;
    all.push_back({name, o});
  };
  add("gn_pcg", SolverType::kGaussNewton, LinearSolverType::kPcg);
  add("gn_pcg_matrix_free", SolverType::kGaussNewton, LinearSolverType::kPcg,
      true);
  add("gn_cholmod", SolverType::kGaussNewton, LinearSolverType::kCholmod);
  add("gn_dense", SolverType::kGaussNewton, LinearSolverType::kDense);
  add("lm_pcg", SolverType::kLevenbergMarquardt, LinearSolverType::kPcg);
  add("lm_cholmod", SolverType::kLevenbergMarquardt,
      LinearSolverType::kCholmod);
  add("lbfgs", SolverType::kLbfgs, LinearSolverType::kPcg);
  add("ceres", SolverType::kCeres, LinearSolverType::kPcg);
  add("lm_minpack_geodesic", SolverType::kLevenbergMarquardt,
      LinearSolverType::kCholmod);
  all.back().options.lm_scaling = LmScaling::kMinpack;
  all.back().options.lm_geodesic_acceleration = true;
  add("dogleg", SolverType::kLevenbergMarquardt, LinearSolverType::kCholmod);
  all.back().options.trust_region = TrustRegion::kDogleg;
  // Linearises at each trial point (reused when taken); poses are on their
  // manifold, which the guard does not check.
  add("lm_evaporation_guard", SolverType::kLevenbergMarquardt,
      LinearSolverType::kCholmod);
  all.back().options.lm_reject_evaporating_steps = true;
  add("newton", SolverType::kNewton, LinearSolverType::kPcg);
  add("bfgs", SolverType::kBfgs, LinearSolverType::kPcg);
  all.back().options.max_iterations = 500;
  add("gradient_descent", SolverType::kGradientDescent, LinearSolverType::kPcg);
  return all;
}

TEST(Solver, EverySolverRecoversPerturbedSparsePoses) {
  for (int num_poses : {10, 40}) {
    SyntheticBundleOptions synth;
    synth.num_poses = num_poses;
    synth.noise = 0.001;
    synth.seed = 3 + num_poses;
    for (const NamedOptions& solver : AllSolvers()) {
      testing::SyntheticBundle bundle = MakeSyntheticBundle(synth);
      const double initial_error =
          MaxPositionError(bundle.problem.Poses(), bundle.truth);
      NllsProblem problem = bundle.problem.BuildNllsProblem();
      const SolverSummary summary = Solve(solver.options, &problem);
      ASSERT_TRUE(summary.IsSolutionUsable())
          << solver.name << ": " << summary.BriefReport();
      const auto poses = bundle.problem.Poses();
      EXPECT_GT(initial_error, 0.02) << solver.name;
      // 20 points per pair with 1 mm noise: the fit is good to ~1 mm.
      EXPECT_LT(MaxPositionError(poses, bundle.truth), 0.005)
          << solver.name << " " << num_poses << " poses "
          << summary.BriefReport();
      EXPECT_LT(MaxRotationError(poses, bundle.truth), 0.005) << solver.name;
      EXPECT_LT(summary.final_cost, summary.initial_cost) << solver.name;
      EXPECT_EQ(summary.per_iteration.front().cost, summary.initial_cost);
    }
  }
}

TEST(Solver, LargeProblemRecovers) {
  SyntheticBundleOptions synth;
  synth.num_poses = 500;
  synth.points_per_pair = 8;
  synth.seed = 9;
  testing::SyntheticBundle bundle = MakeSyntheticBundle(synth);
  NllsProblem problem = bundle.problem.BuildNllsProblem();
  SolverOptions options;
  options.type = SolverType::kGaussNewton;
  options.linear = LinearSolverType::kCholmod;
  options.max_iterations = 10;
  const SolverSummary summary = Solve(options, &problem);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_LT(MaxPositionError(bundle.problem.Poses(), bundle.truth), 0.01)
      << summary.BriefReport();
}

TEST(Solver, DenseTermsRecoverWithoutSparse) {
  SyntheticBundleOptions synth;
  synth.num_poses = 6;
  synth.points_per_pair = 0;
  synth.dense = true;
  synth.init_rotation_noise = 0.005;
  synth.init_translation_noise = 0.01;
  synth.seed = 4;
  for (SolverType type : {SolverType::kGaussNewton, SolverType::kCeres}) {
    testing::SyntheticBundle bundle = MakeSyntheticBundle(synth);
    bundle.problem.terms().color_weight = 0.0;  // depth only
    NllsProblem problem = bundle.problem.BuildNllsProblem();
    SolverOptions options;
    options.type = type;
    options.linear = LinearSolverType::kCholmod;
    options.ceres_linear_solver = CeresLinearSolver::kSparseNormalCholesky;
    options.max_iterations = 20;
    const SolverSummary summary = Solve(options, &problem);
    ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    EXPECT_LT(MaxPositionError(bundle.problem.Poses(), bundle.truth), 0.003)
        << SolverTypeName(type) << " " << summary.BriefReport();
    EXPECT_LT(MaxRotationError(bundle.problem.Poses(), bundle.truth), 0.002);
  }
  // Depth and colour together (BundleFusion's weights) recover too.
  testing::SyntheticBundle bundle = MakeSyntheticBundle(synth);
  bundle.problem.terms().color_weight = 0.1;
  NllsProblem problem = bundle.problem.BuildNllsProblem();
  SolverOptions options;
  options.type = SolverType::kGaussNewton;
  options.linear = LinearSolverType::kPcg;
  options.max_iterations = 10;
  const SolverSummary summary = Solve(options, &problem);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_LT(MaxPositionError(bundle.problem.Poses(), bundle.truth), 0.003)
      << summary.BriefReport();
}

TEST(Solver, RobustLossesRecoverWhereL2DoesNot) {
  SyntheticBundleOptions synth;
  synth.num_poses = 15;
  synth.outlier_fraction = 0.2;
  synth.outlier_offset = 0.5;
  synth.seed = 21;
  auto solve_with = [&](LossType type, double scale) {
    testing::SyntheticBundle bundle = MakeSyntheticBundle(synth);
    NllsProblem problem = bundle.problem.BuildNllsProblem();
    SolverOptions options;
    options.type = SolverType::kLevenbergMarquardt;
    options.linear = LinearSolverType::kCholmod;
    options.max_iterations = 100;
    options.override_loss = true;
    options.loss.type = type;
    options.loss.scale = scale;
    const SolverSummary summary = Solve(options, &problem);
    EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    return MaxPositionError(bundle.problem.Poses(), bundle.truth);
  };
  const double l2 = solve_with(LossType::kL2, 1.0);
  EXPECT_GT(l2, 0.02);
  // Tukey ignores residuals beyond its scale, so its scale must exceed the
  // initial errors (a few cm); the convex ones work with a tight scale.
  for (const auto& [type, scale] :
       {std::pair{LossType::kHuber, 0.01}, std::pair{LossType::kCauchy, 0.01},
        std::pair{LossType::kTukey, 0.3}}) {
    const double error = solve_with(type, scale);
    EXPECT_LT(error, 0.005) << LossTypeName(type) << " (l2: " << l2 << ")";
  }
  // The same through Ceres' loss functions.
  testing::SyntheticBundle bundle = MakeSyntheticBundle(synth);
  bundle.problem.terms().sparse_loss = {LossType::kCauchy, 0.01};
  NllsProblem problem = bundle.problem.BuildNllsProblem();
  SolverOptions ceres;
  ceres.type = SolverType::kCeres;
  ceres.max_iterations = 100;
  const SolverSummary summary = Solve(ceres, &problem);
  EXPECT_LT(MaxPositionError(bundle.problem.Poses(), bundle.truth), 0.005)
      << summary.BriefReport();
}

// Lifting (Zach 2014) beside IRLS on 20 % outliers of 0.5 m from the
// default start (2 cm / 0.02 rad): both recover the poses and reach the same
// robust minimum (a wrong lifted Jacobian or penalty would not). Prints the
// table (kernel, strategy, final robust cost, max position error,
// iterations).
TEST(Solver, LiftingRecoversLikeIrlsWithTwentyPercentOutliers) {
  SyntheticBundleOptions synth;
  synth.num_poses = 15;
  synth.outlier_fraction = 0.2;
  synth.outlier_offset = 0.5;
  synth.seed = 21;
  for (const auto& [type, scale] :
       {std::pair{LossType::kCauchy, 0.01}, std::pair{LossType::kTukey, 0.3},
        std::pair{LossType::kTukey, 0.1}}) {
    double costs[2];
    double errors[2];
    for (RobustStrategy robust :
         {RobustStrategy::kIrls, RobustStrategy::kLifting}) {
      testing::SyntheticBundle bundle = MakeSyntheticBundle(synth);
      NllsProblem problem = bundle.problem.BuildNllsProblem();
      SolverOptions options;
      options.type = SolverType::kLevenbergMarquardt;
      options.linear = LinearSolverType::kCholmod;
      options.max_iterations = 200;
      options.override_loss = true;
      options.loss.type = type;
      options.loss.scale = scale;
      options.robust = robust;
      const SolverSummary summary = Solve(options, &problem);
      ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
      const int k = robust == RobustStrategy::kLifting ? 1 : 0;
      costs[k] = summary.final_cost;
      errors[k] = MaxPositionError(bundle.problem.Poses(), bundle.truth);
      std::printf(
          "%-6s %5.2f %-8s cost %.9e  max position error %.5f m  "
          "%3d iterations %s\n",
          LossTypeName(type), scale, RobustStrategyName(robust),
          summary.final_cost, errors[k], summary.iterations,
          TerminationTypeName(summary.termination));
    }
    EXPECT_LT(errors[1], 0.005) << LossTypeName(type) << " " << scale;
    EXPECT_NEAR(costs[1], costs[0], 1e-6 * costs[0])
        << LossTypeName(type) << " " << scale;
  }
}

// Issue 18 item 4's table: lifting (Zach 2014) against IRLS on a sparse +
// dense bundling problem with 20% sparse outliers (0.5 m), Cauchy and Tukey,
// LM + CHOLMOD from the same start: final cost, inlier recovery (inliers
// whose final residual is below 5 cm, outliers above it; the labels from
// the residuals at the true poses), pose error and time. Both strategies
// recover the poses and every inlier.
TEST(Solver, LiftingAgainstIrlsTable) {
  SyntheticBundleOptions synth;
  synth.num_poses = 20;
  synth.points_per_pair = 20;
  synth.outlier_fraction = 0.2;
  synth.outlier_offset = 0.5;
  synth.dense = true;
  synth.init_rotation_noise = 0.01;
  synth.init_translation_noise = 0.02;
  synth.seed = 23;
  const double threshold = 0.05;  // metres
  auto residual_norm = [](const SparseCorrespondence& c,
                          const std::vector<Pose3d>& poses) {
    return (poses[c.frame_i] * c.point_in_cam_i -
            poses[c.frame_j] * c.point_in_cam_j)
        .norm();
  };
  std::printf(
      "| loss (scale) | robust | final cost | iterations | inliers kept | "
      "outliers rejected | max position error (m) | time (s) |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|\n");
  for (const auto& [type, scale] :
       {std::pair{LossType::kCauchy, 0.01}, std::pair{LossType::kTukey, 0.1}}) {
    for (RobustStrategy robust :
         {RobustStrategy::kIrls, RobustStrategy::kLifting}) {
      testing::SyntheticBundle bundle = MakeSyntheticBundle(synth);
      bundle.problem.terms().dense_pixel_stride = 2;
      NllsProblem problem = bundle.problem.BuildNllsProblem();
      SolverOptions options;
      options.type = SolverType::kLevenbergMarquardt;
      options.linear = LinearSolverType::kCholmod;
      options.max_iterations = 200;
      options.override_loss = true;
      options.loss.type = type;
      options.loss.scale = scale;
      options.robust = robust;
      const SolverSummary summary = Solve(options, &problem);
      ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
      const std::vector<Pose3d> poses = bundle.problem.Poses();
      int inliers = 0;
      int kept = 0;
      int outliers = 0;
      int rejected = 0;
      for (const SparseCorrespondence& c : bundle.problem.sparse()) {
        const bool outlier = residual_norm(c, bundle.truth) > threshold;
        const bool large = residual_norm(c, poses) > threshold;
        inliers += outlier ? 0 : 1;
        kept += !outlier && !large ? 1 : 0;
        outliers += outlier ? 1 : 0;
        rejected += outlier && large ? 1 : 0;
      }
      const double error = MaxPositionError(poses, bundle.truth);
      std::printf(
          "| %s (%.2f) | %s | %.9e | %d | %d / %d | %d / %d | %.5f | %.3f "
          "|\n",
          LossTypeName(type), scale, RobustStrategyName(robust),
          summary.final_cost, summary.iterations, kept, inliers, rejected,
          outliers, error, summary.total_time_s);
      EXPECT_GT(outliers, 0);
      EXPECT_EQ(kept, inliers)
          << LossTypeName(type) << " " << RobustStrategyName(robust);
      EXPECT_LT(error, 0.005);
    }
  }
}

TEST(Solver, GaussNewtonPcgCholmodLmAndCeresReachTheSameMinimum) {
  SyntheticBundleOptions synth;
  synth.num_poses = 25;
  synth.noise = 0.003;
  synth.seed = 8;
  std::vector<std::vector<Pose3d>> results;
  std::vector<double> costs;
  std::vector<std::string> names;
  for (const NamedOptions& solver : AllSolvers()) {
    // First-order methods stop short of 1e-6 of the minimum.
    if (solver.name == "lbfgs" || solver.name == "gn_dense" ||
        solver.name == "gradient_descent") {
      continue;
    }
    testing::SyntheticBundle bundle = MakeSyntheticBundle(synth);
    NllsProblem problem = bundle.problem.BuildNllsProblem();
    SolverOptions options = solver.options;
    // BFGS builds its curvature over about n = 144 iterations.
    options.max_iterations = solver.name == "bfgs" ? 1000 : 100;
    options.function_tolerance = 1e-16;
    options.gradient_tolerance = 1e-14;
    options.parameter_tolerance = 1e-14;
    const SolverSummary summary = Solve(options, &problem);
    ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    results.push_back(bundle.problem.Poses());
    costs.push_back(summary.final_cost);
    names.push_back(solver.name);
  }
  for (size_t k = 1; k < results.size(); ++k) {
    EXPECT_NEAR(costs[k], costs[0], 1e-6 * costs[0])
        << names[k] << " vs " << names[0];
    EXPECT_LT(MaxPositionError(results[k], results[0]), 1e-6)
        << names[k] << " vs " << names[0];
  }
}

TEST(Solver, OneAndTwoThreadsGiveIdenticalPoses) {
  SyntheticBundleOptions synth;
  synth.num_poses = 8;
  synth.dense = true;
  synth.init_rotation_noise = 0.005;
  synth.init_translation_noise = 0.01;
  for (SolverType type : {SolverType::kGaussNewton, SolverType::kLbfgs}) {
    std::vector<std::vector<Pose3d>> poses;
    std::vector<double> costs;
    for (int threads : {1, 2}) {
      testing::SyntheticBundle bundle = MakeSyntheticBundle(synth);
      NllsProblem problem = bundle.problem.BuildNllsProblem();
      SolverOptions options;
      options.type = type;
      options.linear = LinearSolverType::kPcg;
      options.max_iterations = type == SolverType::kLbfgs ? 10 : 3;
      options.num_threads = threads;
      const SolverSummary summary = Solve(options, &problem);
      poses.push_back(bundle.problem.Poses());
      costs.push_back(summary.final_cost);
    }
    EXPECT_EQ(costs[0], costs[1]);
    for (size_t k = 0; k < poses[0].size(); ++k) {
      EXPECT_EQ(poses[0][k].translation(), poses[1][k].translation());
      EXPECT_EQ(poses[0][k].rotation().coeffs(),
                poses[1][k].rotation().coeffs());
    }
  }
}

// r = x - 3 for x < 5, NaN beyond: steps that land past 5 must be rejected.
class NanBeyondFive final : public ResidualTerm {
 public:
  int NumResiduals() const override { return 1; }
  bool Evaluate(const double* const* parameters, double* residuals,
                double* const* jacobians) const override {
    const double x = parameters[0][0];
    residuals[0] = x < 5.0 ? (x - 3.0) * (x - 3.0) * (x - 3.0)
                           : std::numeric_limits<double>::quiet_NaN();
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      jacobians[0][0] = 3.0 * (x - 3.0) * (x - 3.0);
    }
    return true;
  }
};

TEST(Solver, NanGuardRejectsNonFiniteSteps) {
  for (SolverType type :
       {SolverType::kLevenbergMarquardt, SolverType::kGaussNewton,
        SolverType::kLbfgs, SolverType::kGradientDescent, SolverType::kNewton,
        SolverType::kBfgs}) {
    double x = 4.9;  // the GN step to 3 - ... lands well below; start right
    NllsProblem problem;
    problem.AddParameterBlock(&x, 1);
    problem.AddResidualBlock(std::make_unique<NanBeyondFive>(), {0});
    // From 2.0 the cubic's GN step is (x-3)/3 towards 3: finite. From 1e-3
    // above 3 it stays finite too, so provoke it: start at 4.9 with a huge
    // initial LM step (tiny lambda).
    x = 4.9;
    SolverOptions options;
    options.type = type;
    options.linear = LinearSolverType::kDense;
    options.lm_initial_lambda = 1e-12;
    options.max_iterations = 200;
    const SolverSummary summary = Solve(options, &problem);
    EXPECT_TRUE(std::isfinite(x)) << SolverTypeName(type);
    EXPECT_TRUE(std::isfinite(summary.final_cost));
    EXPECT_LT(x, 5.0);
    for (const IterationSummary& it : summary.per_iteration) {
      EXPECT_TRUE(std::isfinite(it.cost));
    }
  }
  // A GN step that is non-finite is reported.
  double y = 100.0;
  NllsProblem problem;
  problem.AddParameterBlock(&y, 1);
  problem.AddResidualBlock(std::make_unique<NanBeyondFive>(), {0});
  SolverOptions options;
  options.type = SolverType::kGaussNewton;
  options.linear = LinearSolverType::kDense;
  const SolverSummary summary = Solve(options, &problem);
  EXPECT_EQ(summary.termination, TerminationType::kFailure);
  EXPECT_NE(summary.message.find("not finite"), std::string::npos)
      << summary.message;
}

TEST(SolverOptions, ValidateAndSetNameTheKey) {
  SolverOptions options;
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;
  options.max_iterations = 0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "solver.max_iterations = 0; must be >= 1");
  options = SolverOptions();
  options.override_loss = true;
  options.loss.scale = -1;
  EXPECT_FALSE(options.Validate(&error));
  // The config key of the scale (solver.loss_scale).
  EXPECT_NE(error.find("solver.loss_scale = -1"), std::string::npos) << error;
  EXPECT_FALSE(CreateSolver(options).ok());

  // A combination Ceres refuses only when it solves.
  options = SolverOptions();
  options.type = SolverType::kCeres;
  options.ceres_minimizer = CeresMinimizer::kDogleg;
  options.ceres_linear_solver = CeresLinearSolver::kCgnr;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("solver.ceres_minimizer = dogleg with "
                       "solver.ceres_linear_solver = cgnr"),
            std::string::npos)
      << error;
  options.ceres_linear_solver = CeresLinearSolver::kDenseSchur;
  EXPECT_TRUE(options.Validate(&error)) << error;

  // Reading the keys from a config: tests/apps/option_fields_test.cc.
  options = SolverOptions();
  options.type = SolverType::kBfgs;
  options.line_search = LineSearchType::kArmijo;
  EXPECT_EQ(options.Name(), "bfgs/armijo");
  options = SolverOptions();
  options.type = SolverType::kLevenbergMarquardt;
  options.trust_region = TrustRegion::kDogleg;
  options.linear = LinearSolverType::kPcg;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("solver.trust_region = dogleg with solver.linear = pcg"),
            std::string::npos)
      << error;
  options.linear = LinearSolverType::kCholmod;
  EXPECT_TRUE(options.Validate(&error)) << error;
  EXPECT_EQ(options.Name(), "dogleg/cholmod");
  options.lm_geodesic_acceleration = true;
  EXPECT_FALSE(options.Validate(&error));
  options = SolverOptions();
  options.robust = RobustStrategy::kLifting;
  EXPECT_EQ(options.Name(), "gauss_newton/pcg+lifting");
  options.type = SolverType::kLbfgs;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("solver.robust = lifting with solver.type = lbfgs"),
            std::string::npos)
      << error;
  options = SolverOptions();
  options.line_search_curvature = 1e-5;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("solver.line_search_curvature = 1e-05; must be in "
                       "(solver.line_search_sufficient_decrease = 0.0001, 1)"),
            std::string::npos)
      << error;
}

// Newton on a problem whose terms give second derivatives uses them (no
// differenced Hessians in the message) and converges quadratically: the
// Rosenbrock function as residuals (10 (y - x^2), 1 - x) from (-1.2, 1).
class Rosenbrock final : public ResidualTerm {
 public:
  int NumResiduals() const override { return 2; }
  bool Evaluate(const double* const* parameters, double* residuals,
                double* const* jacobians) const override {
    const double x = parameters[0][0];
    const double y = parameters[0][1];
    residuals[0] = 10.0 * (y - x * x);
    residuals[1] = 1.0 - x;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      jacobians[0][0] = -20.0 * x;
      jacobians[0][1] = 10.0;
      jacobians[0][2] = -1.0;
      jacobians[0][3] = 0.0;
    }
    return true;
  }
  bool EvaluateResidualHessians(const double* const* parameters,
                                double* hessians) const override {
    const double h[8] = {-20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    std::copy(h, h + 8, hessians);
    return true;
  }
};

TEST(Solver, LineSearchMethodsMinimiseRosenbrock) {
  for (SolverType type :
       {SolverType::kNewton, SolverType::kBfgs, SolverType::kGradientDescent}) {
    for (LineSearchType search :
         {LineSearchType::kArmijo, LineSearchType::kWolfe}) {
      double xy[2] = {-1.2, 1.0};
      NllsProblem problem;
      problem.AddParameterBlock(xy, 2);
      problem.AddResidualBlock(std::make_unique<Rosenbrock>(), {0});
      SolverOptions options;
      options.type = type;
      options.line_search = search;
      options.max_iterations =
          type == SolverType::kGradientDescent ? 50000 : 200;
      options.function_tolerance = 0.0;
      options.parameter_tolerance = 0.0;
      options.gradient_tolerance = 1e-9;
      const SolverSummary summary = Solve(options, &problem);
      const std::string name = options.Name();
      EXPECT_EQ(summary.termination, TerminationType::kConvergence)
          << name << " " << summary.BriefReport() << " " << summary.message;
      EXPECT_NEAR(xy[0], 1.0, 1e-5) << name;
      EXPECT_NEAR(xy[1], 1.0, 1e-5) << name;
      if (type == SolverType::kNewton) {
        // Nocedal & Wright report about 20 iterations for Newton here.
        EXPECT_LE(summary.iterations, 40) << name;
        EXPECT_EQ(summary.message.find("central differences"),
                  std::string::npos)
            << summary.message;
      }
      if (type == SolverType::kBfgs) EXPECT_LE(summary.iterations, 100);
    }
  }
}

TEST(RobustLoss, MatchesCeres) {
  for (LossType type :
       {LossType::kHuber, LossType::kCauchy, LossType::kTukey}) {
    const RobustLoss loss{type, 0.7};
    std::unique_ptr<ceres::LossFunction> ceres_loss(loss.CreateCeresLoss());
    for (double s : {0.0, 0.1, 0.49, 0.5, 2.0, 30.0}) {
      double ours[3];
      double theirs[3];
      loss.Evaluate(s, ours);
      ceres_loss->Evaluate(s, theirs);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(ours[k], theirs[k], 1e-12 * (1 + std::abs(theirs[k])))
            << LossTypeName(type) << " s=" << s << " k=" << k;
      }
    }
  }
}

}  // namespace
}  // namespace bundle
