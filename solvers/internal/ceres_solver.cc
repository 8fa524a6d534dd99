// The Ceres backend: the same terms (their autodiff cost functions), the
// blocks' Ceres manifolds, ceres::LossFunction scaled by the term weight.
// Blocks with a per-residual loss (the dense pairs) become one Ceres block
// per residual row.
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "libbundle/util/parallel_for.h"
#include "libbundle/util/timer.h"
#include "solvers/internal/minimizers.h"

namespace bundle {
namespace internal {
namespace {

ceres::LinearSolverType ToCeres(CeresLinearSolver type) {
  switch (type) {
    case CeresLinearSolver::kSparseNormalCholesky:
      return ceres::SPARSE_NORMAL_CHOLESKY;
    case CeresLinearSolver::kDenseSchur:
      return ceres::DENSE_SCHUR;
    case CeresLinearSolver::kIterativeSchur:
      return ceres::ITERATIVE_SCHUR;
    case CeresLinearSolver::kCgnr:
      return ceres::CGNR;
    case CeresLinearSolver::kDenseQr:
      return ceres::DENSE_QR;
  }
  return ceres::SPARSE_NORMAL_CHOLESKY;
}

class CeresSolver final : public NllsSolver {
 public:
  explicit CeresSolver(const SolverOptions& options) : options_(options) {}
  SolverSummary Solve(NllsProblem* problem) override;

 private:
  const SolverOptions options_;
};

SolverSummary CeresSolver::Solve(NllsProblem* problem) {
  SolverSummary summary;
  summary.solver = options_.Name();
  const Timer total;
  ceres::Problem::Options problem_options;
  problem_options.enable_fast_removal = false;
  ceres::Problem ceres_problem(problem_options);
  for (int b = 0; b < problem->NumParameterBlocks(); ++b) {
    const auto& block = problem->parameter_block(b);
    ceres_problem.AddParameterBlock(block.values, block.size,
                                    block.manifold != nullptr
                                        ? block.manifold->CreateCeresManifold()
                                        : nullptr);
    if (block.constant) ceres_problem.SetParameterBlockConstant(block.values);
  }
  std::vector<double*> parameters;
  // A per-residual loss becomes one Ceres residual block per row, each with
  // its own loss (a ceres::LossFunction acts on a whole block).
  auto add_block = [&](int k, ceres::CostFunction* cost, const RobustLoss& loss,
                       double weight) {
    ceres::LossFunction* ceres_loss = loss.CreateCeresLoss();
    if (weight != 1.0) {
      ceres_loss =
          new ceres::ScaledLoss(ceres_loss, weight, ceres::TAKE_OWNERSHIP);
    }
    parameters.clear();
    for (int b : problem->residual_block(k).blocks) {
      parameters.push_back(problem->parameter_block(b).values);
    }
    ceres_problem.AddResidualBlock(cost, ceres_loss, parameters);
  };
  for (int k = 0; k < problem->NumResidualBlocks(); ++k) {
    const auto& term = problem->residual_block(k);
    const RobustLoss& loss = options_.override_loss ? options_.loss : term.loss;
    if (term.loss_scope == LossScope::kPerResidual) {
      const int rows = term.term->NumResiduals();
      for (int row = 0; row < rows; ++row) {
        ceres::CostFunction* cost = term.term->CreateCeresRowCostFunction(row);
        if (cost == nullptr) {
          summary.termination = TerminationType::kFailure;
          summary.message = "residual block " + std::to_string(k) + " row " +
                            std::to_string(row) + " has no Ceres cost function";
          return summary;
        }
        add_block(k, cost, loss, term.weight);
      }
      continue;
    }
    ceres::CostFunction* cost = term.term->CreateCeresCostFunction();
    if (cost == nullptr) {
      summary.termination = TerminationType::kFailure;
      summary.message =
          "residual block " + std::to_string(k) + " has no Ceres cost function";
      return summary;
    }
    add_block(k, cost, loss, term.weight);
  }
  ceres::Solver::Options options;
  options.max_num_iterations = options_.max_iterations;
  options.function_tolerance = options_.function_tolerance;
  options.gradient_tolerance = options_.gradient_tolerance;
  options.parameter_tolerance = options_.parameter_tolerance;
  options.num_threads = ResolveNumThreads(options_.num_threads);
  options.trust_region_strategy_type =
      options_.ceres_minimizer == CeresMinimizer::kDogleg
          ? ceres::DOGLEG
          : ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ToCeres(options_.ceres_linear_solver);
  options.initial_trust_region_radius = 1.0 / options_.lm_initial_lambda;
  options.max_linear_solver_iterations = options_.pcg_max_iterations;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(options, &ceres_problem, &ceres_summary);

  summary.initial_cost = ceres_summary.initial_cost;
  summary.final_cost = ceres_summary.final_cost;
  summary.message = ceres_summary.message;
  switch (ceres_summary.termination_type) {
    case ceres::CONVERGENCE:
      summary.termination = TerminationType::kConvergence;
      break;
    case ceres::NO_CONVERGENCE:
    case ceres::USER_SUCCESS:
      summary.termination = TerminationType::kNoConvergence;
      break;
    default:
      summary.termination = TerminationType::kFailure;
      break;
  }
  for (const ceres::IterationSummary& it : ceres_summary.iterations) {
    IterationSummary record;
    record.iteration = it.iteration;
    record.cost = it.cost;
    record.gradient_max_norm = it.gradient_max_norm;
    record.step_norm = it.step_norm;
    record.step_accepted = it.step_is_successful;
    record.linear_iterations = it.linear_solver_iterations;
    record.lambda =
        it.trust_region_radius > 0 ? 1.0 / it.trust_region_radius : 0;
    record.time_s = it.iteration_time_in_seconds;
    record.cumulative_time_s = it.cumulative_time_in_seconds;
    summary.total_linear_iterations += it.linear_solver_iterations;
    summary.per_iteration.push_back(record);
  }
  summary.iterations =
      std::max(0, static_cast<int>(ceres_summary.iterations.size()) - 1);
  summary.total_time_s = total.ElapsedSeconds();
  return summary;
}

}  // namespace

std::unique_ptr<NllsSolver> CreateCeresSolver(const SolverOptions& options) {
  return std::make_unique<CeresSolver>(options);
}

}  // namespace internal
}  // namespace bundle
