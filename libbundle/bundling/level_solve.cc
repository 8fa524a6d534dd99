#include "libbundle/bundling/level_solve.h"

#include <algorithm>

#include "solvers/solver.h"

namespace bundle {
namespace {

// Removes every sparse correspondence and dense pair of `pair`.
void RemovePair(const PairKey& pair, BundleProblem* problem) {
  auto& sparse = problem->sparse();
  sparse.erase(std::remove_if(sparse.begin(), sparse.end(),
                              [&](const SparseCorrespondence& c) {
                                return c.frame_i == pair.first &&
                                       c.frame_j == pair.second;
                              }),
               sparse.end());
  auto& dense = problem->dense_pairs();
  dense.erase(std::remove_if(dense.begin(), dense.end(),
                             [&](const DensePair& d) {
                               return d.frame_i == pair.first &&
                                      d.frame_j == pair.second;
                             }),
              dense.end());
}

}  // namespace

bool SolveLevel(const LevelOptions& level, bool dense, int num_threads,
                BundleProblem* problem, std::vector<SolverSummary>* solves) {
  SolverOptions solver = level.solver;
  solver.num_threads = num_threads;
  BundleTermOptions terms = level.terms;
  if (!dense) {
    terms.depth_weight = 0.0;
    terms.color_weight = 0.0;
  }
  const bool scheduled = dense && (!level.depth_weight_schedule.empty() ||
                                   !level.color_weight_schedule.empty());
  auto set_terms = [&] {
    problem->terms() = terms;
    if (level.color_gain && terms.color_weight > 0.0) {
      problem->EstimateColorGains();
    }
  };
  if (!scheduled) {
    set_terms();
    NllsProblem nlls = problem->BuildNllsProblem();
    solves->push_back(Solve(solver, &nlls));
    return solves->back().IsSolutionUsable();
  }
  const int steps = solver.max_iterations;
  solver.max_iterations = 1;
  for (int k = 0; k < steps; ++k) {
    auto at = [k](const std::vector<double>& s, double fallback) {
      if (s.empty()) return fallback;
      return s[std::min<size_t>(k, s.size() - 1)];
    };
    terms.depth_weight =
        at(level.depth_weight_schedule, level.terms.depth_weight);
    terms.color_weight =
        at(level.color_weight_schedule, level.terms.color_weight);
    set_terms();
    NllsProblem nlls = problem->BuildNllsProblem();
    solves->push_back(Solve(solver, &nlls));
    if (!solves->back().IsSolutionUsable()) return false;
  }
  return true;
}

std::vector<PairKey> SolveWithOutlierRemoval(const LevelOptions& level,
                                             bool dense, int num_threads,
                                             BundleProblem* problem,
                                             std::vector<SolverSummary>* solves,
                                             double* max_residual,
                                             bool* usable) {
  std::vector<PairKey> removed;
  *usable = true;
  for (int round = 0;; ++round) {
    if (!SolveLevel(level, dense, num_threads, problem, solves)) {
      *usable = false;
    }
    PairKey worst_pair{-1, -1};
    double worst = 0.0;
    for (const auto& [pair, r] : MaxPairResiduals(*problem)) {
      if (r > worst) {
        worst = r;
        worst_pair = pair;
      }
    }
    *max_residual = worst;
    if (!*usable || worst <= level.max_residual ||
        round >= level.max_outlier_rounds) {
      break;
    }
    RemovePair(worst_pair, problem);
    removed.push_back(worst_pair);
  }
  return removed;
}

std::map<PairKey, double> MaxPairResiduals(const BundleProblem& problem) {
  std::map<PairKey, double> result;
  const std::vector<Pose3d> poses = problem.Poses();
  for (const SparseCorrespondence& c : problem.sparse()) {
    const double r = (poses[c.frame_i] * c.point_in_cam_i -
                      poses[c.frame_j] * c.point_in_cam_j)
                         .norm();
    double& worst = result[{c.frame_i, c.frame_j}];
    worst = std::max(worst, r);
  }
  return result;
}

double MaxResidual(const BundleProblem& problem) {
  double worst = 0.0;
  for (const auto& [pair, r] : MaxPairResiduals(problem)) {
    worst = std::max(worst, r);
  }
  return worst;
}

std::vector<bool> ConnectedPoses(const BundleProblem& problem, int root) {
  const int n = problem.NumPoses();
  std::vector<std::vector<int>> adjacency(n);
  for (const SparseCorrespondence& c : problem.sparse()) {
    adjacency[c.frame_i].push_back(c.frame_j);
    adjacency[c.frame_j].push_back(c.frame_i);
  }
  std::vector<bool> seen(n, false);
  if (n == 0) return seen;
  std::vector<int> stack = {root};
  seen[root] = true;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int w : adjacency[v]) {
      if (!seen[w]) {
        seen[w] = true;
        stack.push_back(w);
      }
    }
  }
  return seen;
}

std::string LastSolveFailure(const std::vector<SolverSummary>& solves) {
  const SolverSummary& failed = solves.back();
  return "solve " + std::to_string(solves.size()) + " (" + failed.solver +
         ") " + TerminationTypeName(failed.termination) + ": " + failed.message;
}

}  // namespace bundle
