// Line-search minimisers of the lectures, on the same evaluator, manifolds
// and robust losses as GN/LM (Nocedal & Wright, "Numerical Optimization",
// 2nd ed.):
//   gradient_descent  p = -g (ch. 3), initial step from the previous
//                     iteration's decrease (eq. 3.60);
//   bfgs              p = -H_inv g with the dense inverse-Hessian update
//                     (eq. 6.17), H_inv_0 scaled by y.s / y.y (eq. 6.20);
//   newton            p = -(H + tau I)^-1 g with the exact Hessian of the
//                     cost, tau from Cholesky with added multiple of the
//                     identity (Alg. 3.3) when H is not positive definite.
// Each step length comes from Armijo backtracking or the strong Wolfe
// search (Alg. 3.5 + 3.6). Tangent steps, gradient differences by identity
// transport (as lbfgs.cc).
//
// Newton's Hessian of E = sum_k 0.5 w rho(|r_k|^2) per block:
//   w (rho' (J^T J + sum_i r_i Hess r_i) + 2 rho'' (J^T r)(J^T r)^T)
// with the terms' second derivatives (ResidualTerm::EvaluateResidualHessians,
// e.g. the NIST models' symbolic ones). When a term has none, the whole
// Hessian is central differences of the analytic gradient instead (step
// 1e-5 (1 + |x_i|) per tangent coordinate; the summary says so).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "libbundle/util/timer.h"
#include "solvers/internal/minimizers.h"
#include "solvers/nlls_evaluator.h"

namespace bundle {
namespace internal {
namespace {

// Dense methods: their n x n matrices beyond this are refused.
constexpr int kMaxDenseParameters = 4000;

std::string Format(const char* format, double a, double b = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b);
  return buffer;
}

struct TrialPoint {
  double step = 0.0;
  double cost = 0.0;
  double slope = 0.0;  // g(step) . p
  Eigen::VectorXd gradient;
  bool finite = false;
};

class LineSearchSolver final : public NllsSolver {
 public:
  explicit LineSearchSolver(const SolverOptions& options) : options_(options) {}
  SolverSummary Solve(NllsProblem* problem) override;

 private:
  // Cost and gradient at state [+] step * p.
  TrialPoint Evaluate(const NllsEvaluator& evaluator,
                      const std::vector<double>& state,
                      const Eigen::VectorXd& p, double step,
                      int* evaluations) const;
  // A step along p from (cost, slope < 0), starting at `initial_step`;
  // nullopt when no acceptable step was found. Leaves the problem at state.
  std::optional<TrialPoint> Search(const NllsEvaluator& evaluator,
                                   const std::vector<double>& state,
                                   const Eigen::VectorXd& p, double cost,
                                   double slope, double initial_step,
                                   int* evaluations, int* non_finite) const;
  std::optional<TrialPoint> Zoom(const NllsEvaluator& evaluator,
                                 const std::vector<double>& state,
                                 const Eigen::VectorXd& p, double cost,
                                 double slope, TrialPoint lo, TrialPoint hi,
                                 int* evaluations, int* non_finite) const;
  // Newton's Hessian at the current point; `exact` says whether every term
  // gave second derivatives.
  bool NewtonHessian(const NllsProblem& problem, const NllsEvaluator& evaluator,
                     const std::vector<double>& state,
                     const Eigen::VectorXd& gradient, Eigen::MatrixXd* H,
                     bool* exact, int* evaluations) const;

  const SolverOptions options_;
};

TrialPoint LineSearchSolver::Evaluate(const NllsEvaluator& evaluator,
                                      const std::vector<double>& state,
                                      const Eigen::VectorXd& p, double step,
                                      int* evaluations) const {
  TrialPoint t;
  t.step = step;
  evaluator.SetStatePlus(state, step * p);
  ++*evaluations;
  t.finite = evaluator.Linearize(&t.cost, &t.gradient, nullptr, false, nullptr);
  if (t.finite) t.slope = t.gradient.dot(p);
  return t;
}

std::optional<TrialPoint> LineSearchSolver::Search(
    const NllsEvaluator& evaluator, const std::vector<double>& state,
    const Eigen::VectorXd& p, double cost, double slope, double initial_step,
    int* evaluations, int* non_finite) const {
  const double c1 = options_.line_search_sufficient_decrease;
  const double c2 = options_.line_search_curvature;
  std::optional<TrialPoint> result;
  if (options_.line_search == LineSearchType::kArmijo) {
    // Backtracking with safeguarded quadratic interpolation.
    double step = initial_step;
    for (int i = 0; i < options_.line_search_max_steps; ++i) {
      TrialPoint t = Evaluate(evaluator, state, p, step, evaluations);
      if (!t.finite) {
        ++*non_finite;
        step *= 0.1;
        continue;
      }
      if (t.cost <= cost + c1 * step * slope) {
        result = std::move(t);
        break;
      }
      const double quadratic =
          -slope * step * step / (2.0 * (t.cost - cost - slope * step));
      step = std::clamp(quadratic, 0.1 * step, 0.5 * step);
    }
    evaluator.SetState(state);
    return result;
  }
  // Strong Wolfe: bracket, then zoom (Nocedal & Wright Alg. 3.5).
  TrialPoint previous;
  previous.step = 0.0;
  previous.cost = cost;
  previous.slope = slope;
  previous.finite = true;
  double step = initial_step;
  for (int i = 0; i < options_.line_search_max_steps; ++i) {
    TrialPoint t = Evaluate(evaluator, state, p, step, evaluations);
    if (!t.finite) {
      ++*non_finite;
      // Beyond the domain: the acceptable steps lie below.
      step = previous.step + 0.1 * (step - previous.step);
      continue;
    }
    if (t.cost > cost + c1 * step * slope ||
        (i > 0 && t.cost >= previous.cost)) {
      result = Zoom(evaluator, state, p, cost, slope, previous, t, evaluations,
                    non_finite);
      break;
    }
    if (std::abs(t.slope) <= -c2 * slope) {
      result = std::move(t);
      break;
    }
    if (t.slope >= 0.0) {
      result = Zoom(evaluator, state, p, cost, slope, t, previous, evaluations,
                    non_finite);
      break;
    }
    previous = std::move(t);
    step *= 2.0;
  }
  evaluator.SetState(state);
  return result;
}

std::optional<TrialPoint> LineSearchSolver::Zoom(
    const NllsEvaluator& evaluator, const std::vector<double>& state,
    const Eigen::VectorXd& p, double cost, double slope, TrialPoint lo,
    TrialPoint hi, int* evaluations, int* non_finite) const {
  const double c1 = options_.line_search_sufficient_decrease;
  const double c2 = options_.line_search_curvature;
  for (int i = 0; i < options_.line_search_max_steps; ++i) {
    // Minimiser of the quadratic through phi(lo), phi'(lo), phi(hi), kept
    // 10 % inside the bracket.
    const double d = hi.step - lo.step;
    double step = lo.step + 0.5 * d;
    if (hi.finite) {
      const double denominator = 2.0 * (hi.cost - lo.cost - lo.slope * d);
      if (denominator > 0.0) step = lo.step - lo.slope * d * d / denominator;
    }
    const double a = std::min(lo.step, hi.step);
    const double b = std::max(lo.step, hi.step);
    step = std::clamp(step, a + 0.1 * (b - a), b - 0.1 * (b - a));
    TrialPoint t = Evaluate(evaluator, state, p, step, evaluations);
    if (!t.finite) {
      ++*non_finite;
      hi = std::move(t);
      continue;
    }
    if (t.cost > cost + c1 * step * slope || t.cost >= lo.cost) {
      hi = std::move(t);
    } else {
      if (std::abs(t.slope) <= -c2 * slope) return t;
      if (t.slope * (hi.step - lo.step) >= 0.0) hi = lo;
      lo = std::move(t);
    }
  }
  // The bracket shrank without the curvature condition: the best point with
  // sufficient decrease will do.
  if (lo.step > 0.0) return lo;
  return std::nullopt;
}

bool LineSearchSolver::NewtonHessian(const NllsProblem& problem,
                                     const NllsEvaluator& evaluator,
                                     const std::vector<double>& state,
                                     const Eigen::VectorXd& gradient,
                                     Eigen::MatrixXd* H, bool* exact,
                                     int* evaluations) const {
  const int n = evaluator.NumEffectiveParameters();
  H->setZero(n, n);
  // Tangent offset of each parameter block (-1: constant), as the evaluator.
  std::vector<int> offset(problem.NumParameterBlocks(), -1);
  int next = 0;
  bool euclidean = true;
  for (int b = 0; b < problem.NumParameterBlocks(); ++b) {
    const auto& block = problem.parameter_block(b);
    if (block.constant) continue;
    offset[b] = next;
    next += block.tangent_size;
    euclidean = euclidean && block.manifold == nullptr;
  }
  *exact = euclidean;
  std::vector<double> residuals;
  std::vector<double> jacobian_values;
  std::vector<double> hessians;
  for (int k = 0; k < problem.NumResidualBlocks() && *exact; ++k) {
    const auto& term = problem.residual_block(k);
    const int m = term.term->NumResiduals();
    std::vector<const double*> parameters;
    std::vector<int> sizes;
    int size = 0;
    for (int b : term.blocks) {
      parameters.push_back(problem.parameter_block(b).values);
      sizes.push_back(problem.parameter_block(b).size);
      size += sizes.back();
    }
    residuals.assign(m, 0.0);
    jacobian_values.assign(static_cast<size_t>(m) * size, 0.0);
    hessians.assign(static_cast<size_t>(m) * size * size, 0.0);
    // The term's Jacobian blocks, each row-major m x size_b.
    std::vector<double*> jacobians;
    int64_t jacobian_offset = 0;
    for (int s : sizes) {
      jacobians.push_back(jacobian_values.data() + jacobian_offset);
      jacobian_offset += static_cast<int64_t>(m) * s;
    }
    if (!term.term->Evaluate(parameters.data(), residuals.data(),
                             jacobians.data()) ||
        !term.term->EvaluateResidualHessians(parameters.data(),
                                             hessians.data())) {
      *exact = false;
      break;
    }
    // Dense J (m x size), in the term's block order.
    Eigen::MatrixXd J(m, size);
    int column = 0;
    for (size_t b = 0; b < sizes.size(); ++b) {
      J.middleCols(column, sizes[b]) =
          Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                         Eigen::RowMajor>>(jacobians[b], m,
                                                           sizes[b]);
      column += sizes[b];
    }
    const Eigen::Map<const Eigen::VectorXd> r(residuals.data(), m);
    const RobustLoss& loss = options_.override_loss ? options_.loss : term.loss;
    // Per-row losses weigh each row alone; a block loss the whole block.
    auto add = [&](const Eigen::MatrixXd& Jr, const Eigen::VectorXd& rr,
                   int first_row) {
      double rho[3];
      loss.Evaluate(rr.squaredNorm(), rho);
      Eigen::MatrixXd local = rho[1] * (Jr.transpose() * Jr);
      for (int i = 0; i < rr.size(); ++i) {
        local += rho[1] * rr[i] *
                 Eigen::Map<const Eigen::MatrixXd>(
                     hessians.data() +
                         static_cast<size_t>(first_row + i) * size * size,
                     size, size);
      }
      const Eigen::VectorXd Jtr = Jr.transpose() * rr;
      local += 2.0 * rho[2] * Jtr * Jtr.transpose();
      local *= term.weight;
      // Scatter into the variable blocks.
      int row_offset = 0;
      for (size_t a = 0; a < sizes.size(); ++a) {
        const int oa = offset[term.blocks[a]];
        int col_offset = 0;
        for (size_t b = 0; b < sizes.size(); ++b) {
          const int ob = offset[term.blocks[b]];
          if (oa >= 0 && ob >= 0) {
            H->block(oa, ob, sizes[a], sizes[b]) +=
                local.block(row_offset, col_offset, sizes[a], sizes[b]);
          }
          col_offset += sizes[b];
        }
        row_offset += sizes[a];
      }
    };
    if (term.loss_scope == LossScope::kPerResidual) {
      for (int i = 0; i < m; ++i) {
        add(J.row(i), r.segment(i, 1), i);
      }
    } else {
      add(J, r, 0);
    }
  }
  if (*exact) return H->allFinite();
  // Central differences of the gradient, symmetrised.
  H->setZero(n, n);
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd plus;
  Eigen::VectorXd minus;
  double cost = 0.0;
  // Tangent coordinate i -> ambient magnitude for the step: the block's
  // largest |value| (a tangent coordinate has no ambient twin on manifolds).
  std::vector<double> magnitude(n, 0.0);
  {
    int tangent = 0;
    int64_t ambient = 0;
    for (int b = 0; b < problem.NumParameterBlocks(); ++b) {
      const auto& block = problem.parameter_block(b);
      if (block.constant) continue;
      double largest = 0.0;
      for (int i = 0; i < block.size; ++i) {
        largest = std::max(largest, std::abs(state[ambient + i]));
      }
      for (int i = 0; i < block.tangent_size; ++i) {
        magnitude[tangent + i] =
            block.manifold == nullptr ? std::abs(state[ambient + i]) : largest;
      }
      tangent += block.tangent_size;
      ambient += block.size;
    }
  }
  for (int i = 0; i < n; ++i) {
    const double h = 1e-5 * (1.0 + magnitude[i]);
    delta[i] = h;
    evaluator.SetStatePlus(state, delta);
    const bool ok_plus =
        evaluator.Linearize(&cost, &plus, nullptr, false, nullptr);
    delta[i] = -h;
    evaluator.SetStatePlus(state, delta);
    const bool ok_minus =
        evaluator.Linearize(&cost, &minus, nullptr, false, nullptr);
    delta[i] = 0.0;
    *evaluations += 2;
    if (!ok_plus || !ok_minus) {
      evaluator.SetState(state);
      return false;
    }
    H->col(i) = (plus - minus) / (2.0 * h);
  }
  evaluator.SetState(state);
  (void)gradient;
  const Eigen::MatrixXd symmetric = 0.5 * (*H + H->transpose());
  *H = symmetric;
  return H->allFinite();
}

SolverSummary LineSearchSolver::Solve(NllsProblem* problem) {
  SolverSummary summary;
  summary.solver = options_.Name();
  const Timer total;
  const NllsEvaluator evaluator(problem, options_.num_threads,
                                options_.override_loss
                                    ? std::optional<RobustLoss>(options_.loss)
                                    : std::nullopt);
  const int n = evaluator.NumEffectiveParameters();
  const bool dense = options_.type != SolverType::kGradientDescent;
  if (dense && n > kMaxDenseParameters) {
    summary.termination = TerminationType::kFailure;
    summary.message = std::string(SolverTypeName(options_.type)) +
                      " keeps a dense n x n matrix; n = " + std::to_string(n) +
                      " > " + std::to_string(kMaxDenseParameters) +
                      " (use lbfgs or gauss_newton)";
    return summary;
  }
  Eigen::VectorXd gradient;
  double cost = 0.0;
  if (!evaluator.Linearize(&cost, &gradient, nullptr, false, nullptr)) {
    summary.termination = TerminationType::kFailure;
    summary.message = "initial cost or gradient is not finite";
    return summary;
  }
  summary.initial_cost = cost;
  summary.final_cost = cost;
  IterationSummary start;
  start.cost = cost;
  start.gradient_max_norm = n > 0 ? gradient.lpNorm<Eigen::Infinity>() : 0.0;
  start.time_s = start.cumulative_time_s = total.ElapsedSeconds();
  summary.per_iteration.push_back(start);
  summary.termination = TerminationType::kNoConvergence;
  summary.message = "reached solver.max_iterations = " +
                    std::to_string(options_.max_iterations);

  std::vector<double> state = evaluator.GetState();
  Eigen::MatrixXd inverse_hessian;  // BFGS; empty until the first pair
  double previous_decrease = 0.0;   // gradient descent: -slope * step
  int num_inexact_hessians = 0;
  int num_regularised = 0;
  for (int iteration = 1; iteration <= options_.max_iterations; ++iteration) {
    const Timer timer;
    const double g_max = n > 0 ? gradient.lpNorm<Eigen::Infinity>() : 0.0;
    if (g_max <= options_.gradient_tolerance) {
      summary.termination = TerminationType::kConvergence;
      summary.message = Format("gradient tolerance: max |g| = %.3e <= %.3e",
                               g_max, options_.gradient_tolerance);
      break;
    }
    summary.iterations = iteration;
    IterationSummary record;
    record.iteration = iteration;
    int evaluations = 0;
    Eigen::VectorXd p;
    double initial_step = 1.0;
    switch (options_.type) {
      case SolverType::kNewton: {
        Eigen::MatrixXd H;
        bool exact = false;
        if (!NewtonHessian(*problem, evaluator, state, gradient, &H, &exact,
                           &evaluations)) {
          summary.termination = TerminationType::kFailure;
          summary.message = "Hessian is not finite";
          break;
        }
        if (!exact) ++num_inexact_hessians;
        // Cholesky with added multiple of the identity (Alg. 3.3).
        const double beta =
            1e-3 * std::max(H.diagonal().cwiseAbs().maxCoeff(), 1e-300);
        const double min_diagonal = H.diagonal().minCoeff();
        double tau = min_diagonal > 0.0 ? 0.0 : beta - min_diagonal;
        Eigen::LLT<Eigen::MatrixXd> llt;
        for (int attempt = 0; attempt < 100; ++attempt) {
          llt.compute(H + tau * Eigen::MatrixXd::Identity(n, n));
          if (llt.info() == Eigen::Success) break;
          tau = std::max(2.0 * tau, beta);
        }
        if (llt.info() != Eigen::Success) {
          summary.termination = TerminationType::kFailure;
          summary.message = "no positive definite shift of the Hessian";
          break;
        }
        if (tau > 0.0) ++num_regularised;
        record.lambda = tau;
        p = -llt.solve(gradient);
        break;
      }
      case SolverType::kBfgs:
        if (inverse_hessian.size() == 0) {
          p = -gradient;
          initial_step = 1.0 / std::max(1.0, gradient.norm());
        } else {
          p = -inverse_hessian * gradient;
        }
        break;
      default:  // gradient descent
        p = -gradient;
        initial_step = previous_decrease > 0.0
                           ? std::min(1.0, 1.01 * 2.0 * previous_decrease /
                                               gradient.squaredNorm())
                           : 1.0 / std::max(1.0, gradient.norm());
        break;
    }
    if (summary.termination == TerminationType::kFailure) break;
    double slope = gradient.dot(p);
    if (!(slope < 0.0)) {
      // Not a descent direction (BFGS after round-off): restart along -g.
      inverse_hessian.resize(0, 0);
      p = -gradient;
      initial_step = 1.0 / std::max(1.0, gradient.norm());
      slope = gradient.dot(p);
    }
    int non_finite = 0;
    std::optional<TrialPoint> found =
        Search(evaluator, state, p, cost, slope, initial_step, &evaluations,
               &non_finite);
    summary.num_non_finite_steps += non_finite;
    record.step_non_finite = non_finite > 0;
    record.linear_iterations = evaluations;  // function evaluations
    summary.total_linear_iterations += evaluations;
    if (!found) {
      summary.termination = TerminationType::kConvergence;
      summary.message =
          "line search found no acceptable step (converged to the precision "
          "of the cost)";
      record.step_accepted = false;
      record.cost = cost;
      record.gradient_max_norm = g_max;
      record.time_s = timer.ElapsedSeconds();
      record.cumulative_time_s = total.ElapsedSeconds();
      summary.per_iteration.push_back(record);
      break;
    }
    const Eigen::VectorXd s = found->step * p;
    const Eigen::VectorXd y = found->gradient - gradient;
    if (options_.type == SolverType::kBfgs) {
      const double sy = s.dot(y);
      if (sy > 1e-12 * s.norm() * y.norm()) {
        if (inverse_hessian.size() == 0) {
          inverse_hessian =
              (sy / y.squaredNorm()) * Eigen::MatrixXd::Identity(n, n);
        }
        const double rho = 1.0 / sy;
        const Eigen::VectorXd Hy = inverse_hessian * y;
        // (I - rho s y^T) H (I - rho y s^T) + rho s s^T, expanded.
        inverse_hessian += (rho * rho * y.dot(Hy) + rho) * s * s.transpose() -
                           rho * (Hy * s.transpose() + s * Hy.transpose());
      }
    }
    previous_decrease = -slope * found->step;
    const double old_cost = cost;
    const double x_norm = NllsEvaluator::StateNorm(state);
    evaluator.SetStatePlus(state, s);
    state = evaluator.GetState();
    cost = found->cost;
    gradient = found->gradient;
    record.cost = cost;
    record.step_norm = s.norm();
    record.gradient_max_norm = gradient.lpNorm<Eigen::Infinity>();
    record.time_s = timer.ElapsedSeconds();
    record.cumulative_time_s = total.ElapsedSeconds();
    summary.per_iteration.push_back(record);
    if (std::abs(old_cost - cost) <= options_.function_tolerance * old_cost) {
      summary.termination = TerminationType::kConvergence;
      summary.message =
          Format("function tolerance: |dcost| / cost = %.3e <= %.3e",
                 std::abs(old_cost - cost) / std::max(old_cost, 1e-300),
                 options_.function_tolerance);
      break;
    }
    if (record.step_norm <= options_.parameter_tolerance *
                                (x_norm + options_.parameter_tolerance)) {
      summary.termination = TerminationType::kConvergence;
      summary.message = Format("parameter tolerance: |step| = %.3e, |x| = %.3e",
                               record.step_norm, x_norm);
      break;
    }
  }
  evaluator.SetState(state);
  summary.final_cost = cost;
  if (summary.num_non_finite_steps > 0) {
    summary.message += "; " + std::to_string(summary.num_non_finite_steps) +
                       " trial point(s) with non-finite cost rejected";
  }
  if (num_inexact_hessians > 0) {
    summary.message += "; " + std::to_string(num_inexact_hessians) +
                       " Hessian(s) by central differences of the gradient "
                       "(a term has no second derivatives)";
  }
  if (num_regularised > 0) {
    summary.message += "; " + std::to_string(num_regularised) +
                       " Hessian(s) shifted to positive definite";
  }
  summary.total_time_s = total.ElapsedSeconds();
  return summary;
}

}  // namespace

std::unique_ptr<NllsSolver> CreateLineSearchSolver(
    const SolverOptions& options) {
  return std::make_unique<LineSearchSolver>(options);
}

}  // namespace internal
}  // namespace bundle
