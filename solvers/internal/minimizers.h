// The concrete solvers behind solver.h's factory (not installed).
#ifndef SOLVERS_INTERNAL_MINIMIZERS_H_
#define SOLVERS_INTERNAL_MINIMIZERS_H_

#include <memory>

#include "solvers/solver.h"

namespace bundle {
namespace internal {

// Gauss-Newton or Levenberg-Marquardt on the normal equations.
std::unique_ptr<NllsSolver> CreateNormalEquationsSolver(
    const SolverOptions& options);
std::unique_ptr<NllsSolver> CreateLbfgsSolver(const SolverOptions& options);
std::unique_ptr<NllsSolver> CreateCeresSolver(const SolverOptions& options);
// GN / LM on the lifted problem of the robust blocks (lifting.cc).
std::unique_ptr<NllsSolver> CreateLiftingSolver(const SolverOptions& options);
// Gradient descent, BFGS or Newton with a line search (line_search.cc).
std::unique_ptr<NllsSolver> CreateLineSearchSolver(
    const SolverOptions& options);

}  // namespace internal
}  // namespace bundle

#endif  // SOLVERS_INTERNAL_MINIMIZERS_H_
