// A reference optimum of a bundling problem, for `bundlekit compare` and the
// regression tests: the cost every solver config is measured against.
//
// The dense terms re-make their association (residuals/dense_pair.h) at
// every evaluation, so the energy is piecewise smooth: a solver can stop
// where pixels switch between neighbours of frame i and its model no
// longer predicts the cost, and "converged" then only means that its own
// test fired (Gauss-Newton can even cycle there). The reference therefore
// ends on a point that is a minimum of the smooth piece it lies on:
//   1. Levenberg-Marquardt + CHOLMOD (`solver`) on the live energy, to
//      convergence;
//   2. rounds of: freeze the association at the current poses, solve the
//      (smooth) frozen energy to convergence, re-associate at the new poses;
//      a round's point is kept while the live cost does not rise, until one
//      changes no row's association (a fixed point: live and frozen
//      energies agree there, the live gradient vanishes) or
//      `max_frozen_rounds` rounds.
// Where rows keep switching (pixels on an association boundary at the
// optimum: the live minimum lies on a discontinuity), no point is a smooth
// minimum of the live energy; the summary then gives the resolution of the
// energy, |live - frozen| / live at the last frozen optimum: the cost step
// of those switches, below which no solver of the live energy can resolve
// its optimum. The reference cost is the lowest live cost of the points
// above.
// Problems without dense pairs need only step 1.
#ifndef LIBBUNDLE_BUNDLING_PROBLEM_BUNDLE_REFERENCE_H_
#define LIBBUNDLE_BUNDLING_PROBLEM_BUNDLE_REFERENCE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "libbundle/bundling/problem/bundle_problem.h"
#include "solvers/solver_options.h"
#include "solvers/solver_summary.h"

namespace bundle {

struct BundleReferenceOptions {
  // The solves of both steps (a robust loss in it applies to all of them).
  SolverOptions solver;
  // Frozen rounds at most (>= 1).
  int max_frozen_rounds = 8;
};

// Levenberg-Marquardt + CHOLMOD to tight tolerances: the reference solver,
// with `loss_from`'s robust loss override and threads.
SolverOptions ReferenceSolverOptions(const SolverOptions& loss_from);

struct ReferenceSummary {
  // The last frozen solve converged: the smooth piece of the association
  // there is minimised (without dense pairs: the live solve converged).
  bool converged = false;
  // The kept point is a fixed point of the association (no dense pairs:
  // true).
  bool fixed_point = false;
  // The lowest live cost found (the reference cost), at the final poses.
  double cost = 0.0;
  // Max |gradient| of the live energy at the final poses (rows that switch
  // association there contribute), and of the smooth piece the kept solve
  // minimised (its final gradient).
  double gradient_max_norm = 0.0;
  double smooth_gradient_max_norm = 0.0;
  // At the last frozen optimum: its frozen cost, the rows whose association
  // differs there and |live - frozen| / live (0 at a fixed point).
  double frozen_optimum_cost = 0.0;
  int64_t last_frozen_changes = 0;
  double association_resolution = 0.0;
  SolverSummary live;                 // step 1
  std::vector<SolverSummary> frozen;  // step 2, one per round
  // Rows whose live association changed during each frozen round.
  std::vector<int64_t> association_changes;
  int64_t num_dense_rows = 0;
  double total_time_s = 0.0;
  // One line: what was done and how it ended, with numbers.
  std::string message;
};

// Solves `problem` from its current poses and leaves it at the reference
// point.
ReferenceSummary SolveReference(const BundleReferenceOptions& options,
                                BundleProblem* problem);

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_PROBLEM_BUNDLE_REFERENCE_H_
