// L-BFGS (Nocedal & Wright, Alg. 7.4, two-loop recursion) with a backtracking
// Armijo line search, on the same evaluator and manifolds as GN/LM. The
// curvature pair (s, y) uses the tangent step and the gradient difference
// (vector transport by identity); pairs with s.y <= eps |s||y| are skipped.
#include <cmath>
#include <cstdio>
#include <deque>
#include <optional>

#include "libbundle/util/timer.h"
#include "solvers/internal/minimizers.h"
#include "solvers/nlls_evaluator.h"

namespace bundle {
namespace internal {
namespace {

class LbfgsSolver final : public NllsSolver {
 public:
  explicit LbfgsSolver(const SolverOptions& options) : options_(options) {}
  SolverSummary Solve(NllsProblem* problem) override;

 private:
  const SolverOptions options_;
};

SolverSummary LbfgsSolver::Solve(NllsProblem* problem) {
  SolverSummary summary;
  summary.solver = options_.Name();
  const Timer total;
  const NllsEvaluator evaluator(problem, options_.num_threads,
                                options_.override_loss
                                    ? std::optional<RobustLoss>(options_.loss)
                                    : std::nullopt);
  Eigen::VectorXd gradient;
  double cost = 0.0;
  if (!evaluator.Linearize(&cost, &gradient, nullptr, false, nullptr)) {
    summary.termination = TerminationType::kFailure;
    summary.message = "initial cost or gradient is not finite";
    return summary;
  }
  summary.initial_cost = cost;
  IterationSummary start;
  start.cost = cost;
  start.gradient_max_norm =
      gradient.size() > 0 ? gradient.lpNorm<Eigen::Infinity>() : 0.0;
  start.time_s = start.cumulative_time_s = total.ElapsedSeconds();
  summary.per_iteration.push_back(start);
  summary.termination = TerminationType::kNoConvergence;
  summary.message = "reached solver.max_iterations = " +
                    std::to_string(options_.max_iterations);

  std::vector<double> state = evaluator.GetState();
  std::deque<Eigen::VectorXd> s_list;
  std::deque<Eigen::VectorXd> y_list;
  std::deque<double> rho_list;
  Eigen::VectorXd direction;
  Eigen::VectorXd new_gradient;
  for (int iteration = 1; iteration <= options_.max_iterations; ++iteration) {
    const Timer timer;
    const double g_max =
        gradient.size() > 0 ? gradient.lpNorm<Eigen::Infinity>() : 0.0;
    if (g_max <= options_.gradient_tolerance) {
      summary.termination = TerminationType::kConvergence;
      summary.message =
          "gradient tolerance: max |g| = " + std::to_string(g_max);
      break;
    }
    summary.iterations = iteration;
    // Two-loop recursion: direction = -H_k g.
    Eigen::VectorXd q = gradient;
    const int m = static_cast<int>(s_list.size());
    std::vector<double> alpha(m);
    for (int i = m - 1; i >= 0; --i) {
      alpha[i] = rho_list[i] * s_list[i].dot(q);
      q -= alpha[i] * y_list[i];
    }
    double initial_step = 1.0;
    if (m > 0) {
      q *= s_list.back().dot(y_list.back()) / y_list.back().squaredNorm();
    } else {
      // First step (or after a reset): unit length along -g.
      initial_step = 1.0 / std::max(1.0, gradient.norm());
    }
    for (int i = 0; i < m; ++i) {
      const double beta = rho_list[i] * y_list[i].dot(q);
      q += (alpha[i] - beta) * s_list[i];
    }
    direction = -q;
    double slope = gradient.dot(direction);
    if (!(slope < 0.0)) {  // not a descent direction: reset the memory
      s_list.clear();
      y_list.clear();
      rho_list.clear();
      direction = -gradient;
      initial_step = 1.0 / std::max(1.0, gradient.norm());
      slope = gradient.dot(direction);
    }
    // Backtracking Armijo line search.
    double step = initial_step;
    double new_cost = 0.0;
    bool found = false;
    IterationSummary record;
    record.iteration = iteration;
    for (int ls = 0; ls < options_.lbfgs_max_line_search_steps; ++ls) {
      evaluator.SetStatePlus(state, step * direction);
      ++record.linear_iterations;  // function evaluations of the search
      if (!evaluator.Cost(&new_cost)) {
        record.step_non_finite = true;
        ++summary.num_non_finite_steps;
      } else if (new_cost <= cost + options_.lbfgs_armijo * step * slope) {
        found = true;
        break;
      }
      step *= 0.5;
    }
    summary.total_linear_iterations += record.linear_iterations;
    if (!found) {
      evaluator.SetState(state);
      summary.termination = TerminationType::kConvergence;
      summary.message =
          "line search found no decrease (converged to the "
          "precision of the cost)";
      break;
    }
    if (!evaluator.Linearize(&new_cost, &new_gradient, nullptr, false,
                             nullptr)) {
      evaluator.SetState(state);
      summary.termination = TerminationType::kFailure;
      summary.message = "gradient is not finite at the accepted point";
      break;
    }
    const Eigen::VectorXd s = step * direction;
    const Eigen::VectorXd y = new_gradient - gradient;
    const double sy = s.dot(y);
    if (sy > 1e-12 * s.norm() * y.norm()) {
      s_list.push_back(s);
      y_list.push_back(y);
      rho_list.push_back(1.0 / sy);
      if (static_cast<int>(s_list.size()) > options_.lbfgs_memory) {
        s_list.pop_front();
        y_list.pop_front();
        rho_list.pop_front();
      }
    }
    const double old_cost = cost;
    const double x_norm = NllsEvaluator::StateNorm(state);
    state = evaluator.GetState();
    cost = new_cost;
    gradient = new_gradient;
    record.cost = cost;
    record.step_norm = s.norm();
    record.gradient_max_norm = gradient.lpNorm<Eigen::Infinity>();
    record.time_s = timer.ElapsedSeconds();
    record.cumulative_time_s = total.ElapsedSeconds();
    summary.per_iteration.push_back(record);
    if (std::abs(old_cost - cost) <= options_.function_tolerance * old_cost) {
      summary.termination = TerminationType::kConvergence;
      summary.message = "function tolerance";
      break;
    }
    if (record.step_norm <= options_.parameter_tolerance *
                                (x_norm + options_.parameter_tolerance)) {
      summary.termination = TerminationType::kConvergence;
      summary.message = "parameter tolerance";
      break;
    }
  }
  summary.final_cost = cost;
  if (summary.num_non_finite_steps > 0) {
    summary.message += "; " + std::to_string(summary.num_non_finite_steps) +
                       " trial point(s) with non-finite cost rejected";
  }
  summary.total_time_s = total.ElapsedSeconds();
  return summary;
}

}  // namespace

std::unique_ptr<NllsSolver> CreateLbfgsSolver(const SolverOptions& options) {
  return std::make_unique<LbfgsSolver>(options);
}

}  // namespace internal
}  // namespace bundle
