// Solver benchmarks on synthetic bundling problems
// (tests/testing/synthetic_bundle.h): 50 / 200 / 1000 poses, sparse only and
// sparse + dense (80x60 frames, every 4th pixel, depth + colour, neighbour
// pairs both ways). Each run solves from the same perturbed start; counters
// report the final cost, iterations, and seconds per iteration.
//   build-*/benchmarks/solver_benchmark --benchmark_filter='/200/1'
// BM_TimeToSameCost solves with GN + PCG and with Ceres LM (sparse normal
// Cholesky) from the same start and reports, for each, the wall time from
// the Solve() call (problem set-up included) until its cost first reached
// the higher of the two final costs, and their ratio (issue 18: time to
// the same cost, not time per iteration).
//   solver_benchmark --benchmark_filter='TimeToSameCost/poses:1000/dense:1'
// BM_Linearize times one evaluation of cost, gradient and normal equations.
#include <algorithm>
#include <limits>
#include <map>
#include <memory>
#include <tuple>

#include <benchmark/benchmark.h>

#include "solvers/nlls_evaluator.h"
#include "solvers/solver.h"
#include "tests/testing/synthetic_bundle.h"

namespace bundle {
namespace {

struct Fixture {
  testing::SyntheticBundle bundle;
  std::vector<Pose3d> initial;
  NllsProblem problem;
};

Fixture* GetFixture(int num_poses, bool dense) {
  static auto* cache =
      new std::map<std::pair<int, bool>, std::unique_ptr<Fixture>>();
  auto& slot = (*cache)[{num_poses, dense}];
  if (slot == nullptr) {
    slot = std::make_unique<Fixture>();
    testing::SyntheticBundleOptions synth;
    synth.num_poses = num_poses;
    synth.points_per_pair = 20;
    synth.dense = dense;
    synth.init_rotation_noise = 0.005;
    synth.init_translation_noise = 0.01;
    synth.seed = 17;
    slot->bundle = testing::MakeSyntheticBundle(synth);
    slot->bundle.problem.terms().dense_pixel_stride = 4;
    slot->initial = slot->bundle.problem.Poses();
    slot->problem = slot->bundle.problem.BuildNllsProblem();
  }
  return slot.get();
}

enum Config { kGnPcg, kGnCholmod, kLmPcg, kLbfgs, kCeres };

SolverOptions OptionsFor(Config config) {
  SolverOptions options;
  options.num_threads = 0;
  options.max_iterations = 10;
  options.function_tolerance = 1e-8;
  options.pcg_max_iterations = 100;
  options.pcg_relative_tolerance = 1e-6;
  switch (config) {
    case kGnPcg:
      options.type = SolverType::kGaussNewton;
      options.linear = LinearSolverType::kPcg;
      break;
    case kGnCholmod:
      options.type = SolverType::kGaussNewton;
      options.linear = LinearSolverType::kCholmod;
      break;
    case kLmPcg:
      options.type = SolverType::kLevenbergMarquardt;
      options.linear = LinearSolverType::kPcg;
      break;
    case kLbfgs:
      options.type = SolverType::kLbfgs;
      options.max_iterations = 300;
      break;
    case kCeres:
      options.type = SolverType::kCeres;
      options.ceres_minimizer = CeresMinimizer::kLevenbergMarquardt;
      options.ceres_linear_solver = CeresLinearSolver::kSparseNormalCholesky;
      break;
  }
  return options;
}

void BM_Solve(benchmark::State& state) {
  const int num_poses = static_cast<int>(state.range(0));
  const bool dense = state.range(1) != 0;
  const Config config = static_cast<Config>(state.range(2));
  Fixture* fixture = GetFixture(num_poses, dense);
  const SolverOptions options = OptionsFor(config);
  SolverSummary summary;
  for (auto _ : state) {
    state.PauseTiming();
    for (int i = 0; i < num_poses; ++i) {
      fixture->bundle.problem.SetPose(i, fixture->initial[i]);
    }
    state.ResumeTiming();
    summary = Solve(options, &fixture->problem);
  }
  state.SetLabel(options.Name());
  state.counters["residual_blocks"] = fixture->problem.NumResidualBlocks();
  state.counters["initial_cost"] = summary.initial_cost;
  state.counters["final_cost"] = summary.final_cost;
  state.counters["iterations"] = summary.iterations;
  state.counters["s_per_iteration"] =
      summary.total_time_s / std::max(1, summary.iterations);
  state.counters["max_position_error_m"] = testing::MaxPositionError(
      fixture->bundle.problem.Poses(), fixture->bundle.truth);
}

void Arguments(benchmark::internal::Benchmark* b) {
  for (int poses : {50, 200, 1000}) {
    for (int dense : {0, 1}) {
      for (int config : {kGnPcg, kGnCholmod, kLmPcg, kLbfgs, kCeres}) {
        b->Args({poses, dense, config});
      }
    }
  }
}

BENCHMARK(BM_Solve)
    ->Apply(Arguments)
    ->ArgNames({"poses", "dense", "solver"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Wall time from the Solve() call until the cost first reached `target`
// (set-up before the first iteration included); infinity if never.
double TimeToCost(const SolverSummary& summary, double target) {
  if (summary.per_iteration.empty()) {
    return std::numeric_limits<double>::infinity();
  }
  // What Solve() spent outside the minimiser's clock (Ceres: building the
  // ceres::Problem); ~0 for the hand-written solvers.
  const double setup =
      std::max(0.0, summary.total_time_s -
                        summary.per_iteration.back().cumulative_time_s);
  for (const IterationSummary& it : summary.per_iteration) {
    if (it.cost <= target) return setup + it.cumulative_time_s;
  }
  return std::numeric_limits<double>::infinity();
}

void BM_TimeToSameCost(benchmark::State& state) {
  const int num_poses = static_cast<int>(state.range(0));
  const bool dense = state.range(1) != 0;
  Fixture* fixture = GetFixture(num_poses, dense);
  const SolverOptions gn = OptionsFor(kGnPcg);
  const SolverOptions ceres = OptionsFor(kCeres);
  SolverSummary gn_summary;
  SolverSummary ceres_summary;
  for (auto _ : state) {
    for (int i = 0; i < num_poses; ++i) {
      fixture->bundle.problem.SetPose(i, fixture->initial[i]);
    }
    gn_summary = Solve(gn, &fixture->problem);
    for (int i = 0; i < num_poses; ++i) {
      fixture->bundle.problem.SetPose(i, fixture->initial[i]);
    }
    ceres_summary = Solve(ceres, &fixture->problem);
  }
  // The cost both reached (relative slack for the last digits).
  const double target =
      std::max(gn_summary.final_cost, ceres_summary.final_cost) * (1 + 1e-9);
  const double gn_time = TimeToCost(gn_summary, target);
  const double ceres_time = TimeToCost(ceres_summary, target);
  state.counters["target_cost"] = target;
  state.counters["gn_pcg_final_cost"] = gn_summary.final_cost;
  state.counters["ceres_final_cost"] = ceres_summary.final_cost;
  state.counters["gn_pcg_s"] = gn_time;
  state.counters["ceres_s"] = ceres_time;
  state.counters["gn_pcg_total_s"] = gn_summary.total_time_s;
  state.counters["ceres_total_s"] = ceres_summary.total_time_s;
  state.counters["speedup"] = ceres_time / gn_time;
}

BENCHMARK(BM_TimeToSameCost)
    ->ArgsProduct({{50, 200, 1000}, {0, 1}})
    ->ArgNames({"poses", "dense"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// One Linearize (cost, gradient, assembled normal equations) at the start.
void BM_Linearize(benchmark::State& state) {
  const int num_poses = static_cast<int>(state.range(0));
  const bool dense = state.range(1) != 0;
  const int threads = static_cast<int>(state.range(2));
  Fixture* fixture = GetFixture(num_poses, dense);
  for (int i = 0; i < num_poses; ++i) {
    fixture->bundle.problem.SetPose(i, fixture->initial[i]);
  }
  const NllsEvaluator evaluator(&fixture->problem, threads);
  BlockSparseSymmetricMatrix H = evaluator.CreateHessian();
  Eigen::VectorXd gradient;
  double cost = 0.0;
  for (auto _ : state) {
    evaluator.Linearize(&cost, &gradient, &H, false, nullptr);
    benchmark::DoNotOptimize(H.values().data());
  }
  state.counters["cost"] = cost;
  state.counters["residuals"] = static_cast<double>(evaluator.NumResiduals());
}

BENCHMARK(BM_Linearize)
    ->ArgsProduct({{200, 1000}, {1}, {1, 2}})
    ->ArgNames({"poses", "dense", "threads"})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bundle
