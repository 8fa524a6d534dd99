#include "solvers/solver.h"

#include "solvers/internal/minimizers.h"

namespace bundle {

StatusOr<std::unique_ptr<NllsSolver>> CreateSolver(
    const SolverOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  switch (options.type) {
    case SolverType::kGaussNewton:
    case SolverType::kLevenbergMarquardt:
      if (options.robust == RobustStrategy::kLifting) {
        return internal::CreateLiftingSolver(options);
      }
      return internal::CreateNormalEquationsSolver(options);
    case SolverType::kLbfgs:
      return internal::CreateLbfgsSolver(options);
    case SolverType::kCeres:
      return internal::CreateCeresSolver(options);
    case SolverType::kGradientDescent:
    case SolverType::kNewton:
    case SolverType::kBfgs:
      return internal::CreateLineSearchSolver(options);
  }
  return InvalidArgument("solver.type: unknown value");
}

SolverSummary Solve(const SolverOptions& options, NllsProblem* problem) {
  auto solver = CreateSolver(options);
  CHECK(solver.ok()) << solver.status().ToString();
  return (*solver)->Solve(problem);
}

}  // namespace bundle
