// One interface for every solver (COLMAP's BundleAdjuster pattern), created
// from SolverOptions by a factory:
//   gauss_newton / levenberg_marquardt (written here) with pcg | cholmod |
//     dense linear solvers, on each block's manifold (Manifold of
//     nlls_problem.h), robust losses by IRLS; LM with the
//     scalings, damping updates and geodesic acceleration of
//     solver_options.h, or Powell's dogleg (solver.trust_region);
//   gradient_descent / bfgs / newton (line_search.cc): a direction and an
//     Armijo or strong-Wolfe line search on the same evaluator; bfgs and
//     newton keep dense n x n matrices (small problems only);
//   lbfgs: written here (not Ceres' GradientProblemSolver) so it runs on the
//     same parallel deterministic evaluator and the same manifolds/IRLS as
//     GN/LM and its iterations appear in the same SolverSummary;
//   ceres: ceres::Problem over the terms' autodiff cost functions, the
//     blocks' Ceres manifolds and ceres::LossFunction.
// Solve() leaves the parameter values at the best point found (for GN the
// last accepted point) and returns the summary.
#ifndef SOLVERS_SOLVER_H_
#define SOLVERS_SOLVER_H_

#include <memory>

#include "libbundle/util/status.h"
#include "solvers/nlls_problem.h"
#include "solvers/solver_options.h"
#include "solvers/solver_summary.h"

namespace bundle {

class NllsSolver {
 public:
  virtual ~NllsSolver() = default;
  virtual SolverSummary Solve(NllsProblem* problem) = 0;
};

// InvalidArgument when the options do not validate.
StatusOr<std::unique_ptr<NllsSolver>> CreateSolver(
    const SolverOptions& options);

// Convenience: create, solve, return the summary (CHECKs valid options).
SolverSummary Solve(const SolverOptions& options, NllsProblem* problem);

}  // namespace bundle

#endif  // SOLVERS_SOLVER_H_
