// Gauss-Newton, Levenberg-Marquardt (with the scalings, damping updates,
// geodesic acceleration and evaporation guard of solver_options.h) and
// Powell's dogleg on the block-sparse normal equations.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include <glog/logging.h>

#include "libbundle/util/timer.h"
#include "solvers/internal/minimizers.h"
#include "solvers/internal/pcg.h"
#include "solvers/internal/sparse_cholesky.h"
#include "solvers/nlls_evaluator.h"

namespace bundle {
namespace internal {
namespace {

std::string Format(const char* format, double a, double b) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, a, b);
  return buffer;
}

// y = (J^T J + diag(d)) x with the stored weighted Jacobian.
class MatrixFreeOperator final : public LinearOperator {
 public:
  MatrixFreeOperator(const NllsEvaluator* evaluator,
                     const WeightedJacobian* jacobian,
                     const Eigen::VectorXd* diagonal)
      : evaluator_(evaluator), jacobian_(jacobian), diagonal_(diagonal) {}
  int64_t Size() const override { return evaluator_->NumEffectiveParameters(); }
  void Apply(const double* x, double* y) const override {
    evaluator_->MultiplyJtJ(*jacobian_, x, y);
    if (diagonal_->size() > 0) {
      for (int64_t i = 0; i < Size(); ++i) y[i] += (*diagonal_)[i] * x[i];
    }
  }

 private:
  const NllsEvaluator* evaluator_;
  const WeightedJacobian* jacobian_;
  const Eigen::VectorXd* diagonal_;
};

class NormalEquationsSolver final : public NllsSolver {
 public:
  explicit NormalEquationsSolver(const SolverOptions& options)
      : options_(options) {}

  SolverSummary Solve(NllsProblem* problem) override;

 private:
  // Solves (H + diag(d)) x = rhs with the configured linear solver.
  bool SolveLinear(const NllsEvaluator& evaluator,
                   const BlockSparseSymmetricMatrix& H,
                   const WeightedJacobian& jacobian,
                   const Eigen::VectorXd& diagonal, const Eigen::VectorXd& rhs,
                   Eigen::VectorXd* x, int* iterations, std::string* message);
  // (H) x (without damping), for the LM model decrease.
  void MultiplyH(const NllsEvaluator& evaluator,
                 const BlockSparseSymmetricMatrix& H,
                 const WeightedJacobian& jacobian, const Eigen::VectorXd& x,
                 Eigen::VectorXd* y) const;

  // The damping / trust-region scaling d from diag(H) (lm_scaling); `first`
  // starts the running maximum of kMinpack.
  void UpdateScaling(const BlockSparseSymmetricMatrix& H, int64_t n, bool first,
                     Eigen::VectorXd* scaling);
  // The geodesic acceleration of the LM step `velocity` at `state` (where
  // the residuals are `residuals`); false when the shifted residuals are not
  // finite or the linear solve fails.
  bool GeodesicAcceleration(
      const NllsEvaluator& evaluator, const BlockSparseSymmetricMatrix& H,
      const WeightedJacobian& jacobian, const Eigen::VectorXd& diagonal,
      const std::vector<double>& state, const Eigen::VectorXd& residuals,
      const Eigen::VectorXd& velocity, Eigen::VectorXd* acceleration,
      int* linear_iterations);

  const SolverOptions options_;
  Eigen::VectorXd jacobi_floor_;  // LmScaling::kJacobi, set at the start
  CholmodSolver cholmod_;
  PcgScratch pcg_scratch_;
};

bool NormalEquationsSolver::SolveLinear(const NllsEvaluator& evaluator,
                                        const BlockSparseSymmetricMatrix& H,
                                        const WeightedJacobian& jacobian,
                                        const Eigen::VectorXd& diagonal,
                                        const Eigen::VectorXd& rhs,
                                        Eigen::VectorXd* x, int* iterations,
                                        std::string* message) {
  *iterations = 1;
  switch (options_.linear) {
    case LinearSolverType::kDense:
      return SolveDenseLdlt(H, diagonal, rhs, x, message);
    case LinearSolverType::kCholmod:
      return cholmod_.Solve(H, diagonal, rhs, x, message);
    case LinearSolverType::kPcg: {
      PcgOptions pcg;
      pcg.max_iterations = options_.pcg_max_iterations;
      pcg.relative_tolerance = options_.pcg_relative_tolerance;
      const BlockJacobiPreconditioner preconditioner(H, diagonal,
                                                     evaluator.num_threads());
      x->setZero(rhs.size());
      PcgSummary summary;
      if (options_.pcg_matrix_free) {
        const MatrixFreeOperator op(&evaluator, &jacobian, &diagonal);
        summary = SolvePcg(op, &preconditioner, rhs, pcg, &pcg_scratch_, x);
      } else {
        const BlockSparseOperator op(&H, &diagonal, evaluator.num_threads());
        summary = SolvePcg(op, &preconditioner, rhs, pcg, &pcg_scratch_, x);
      }
      *iterations = summary.iterations;
      if (!x->allFinite()) {
        *message = "PCG: non-finite solution";
        return false;
      }
      if (summary.iterations == 0 && !summary.converged) {
        *message = summary.message;
        return false;
      }
      return true;
    }
  }
  return false;
}

void NormalEquationsSolver::MultiplyH(const NllsEvaluator& evaluator,
                                      const BlockSparseSymmetricMatrix& H,
                                      const WeightedJacobian& jacobian,
                                      const Eigen::VectorXd& x,
                                      Eigen::VectorXd* y) const {
  y->resize(x.size());
  if (options_.linear == LinearSolverType::kPcg && options_.pcg_matrix_free) {
    evaluator.MultiplyJtJ(jacobian, x.data(), y->data());
  } else {
    H.Multiply(x.data(), y->data(), nullptr, evaluator.num_threads());
  }
}

// The lambda floor: below it a damped system is the undamped one in double
// precision, and a rejected step could not raise lambda = 0 again.
constexpr double kMinLambda = 1e-20;

// Whether every residual block is plain least squares (what geodesic
// acceleration's second directional derivative of r assumes).
bool IsPlainLeastSquares(const NllsProblem& problem,
                         const SolverOptions& options) {
  if (options.override_loss) return options.loss.type == LossType::kL2;
  for (int k = 0; k < problem.NumResidualBlocks(); ++k) {
    if (problem.residual_block(k).loss.type != LossType::kL2) return false;
  }
  return true;
}

// |x|_D = sqrt(sum_i d_i x_i^2).
double ScaledNorm(const Eigen::VectorXd& d, const Eigen::VectorXd& x) {
  return std::sqrt((d.array() * x.array().square()).sum());
}

// lm_reject_evaporating_steps: which parameters still move the residuals in
// double precision, sqrt(H_jj) m_j > eps |r| with |r| = sqrt(2 cost) and m_j
// the largest |x_j| seen (+inf on a manifold: never evaporated).
class EvaporationGuard {
 public:
  // Records an accepted point: its magnitudes join m, and which parameters
  // move the residuals there.
  void Accept(const NllsEvaluator& evaluator, const std::vector<double>& state,
              const BlockSparseSymmetricMatrix& H, double cost) {
    const Eigen::VectorXd magnitudes = evaluator.TangentMagnitudes(state);
    largest_ =
        largest_.size() == 0 ? magnitudes : largest_.cwiseMax(magnitudes);
    moving_ = Moving(largest_, H, cost);
  }
  // Whether a parameter that moved the residuals at the last accepted point
  // does not at the trial point `state` (linearised into H, cost).
  bool Evaporates(const NllsEvaluator& evaluator,
                  const std::vector<double>& state,
                  const BlockSparseSymmetricMatrix& H, double cost) const {
    const std::vector<bool> moving =
        Moving(largest_.cwiseMax(evaluator.TangentMagnitudes(state)), H, cost);
    for (size_t j = 0; j < moving.size(); ++j) {
      if (moving_[j] && !moving[j]) return true;
    }
    return false;
  }

 private:
  static std::vector<bool> Moving(const Eigen::VectorXd& largest,
                                  const BlockSparseSymmetricMatrix& H,
                                  double cost) {
    const double rounding = std::numeric_limits<double>::epsilon() *
                            std::sqrt(2.0 * std::max(cost, 0.0));
    std::vector<bool> moving(largest.size());
    for (int b = 0; b < H.num_block_rows(); ++b) {
      const int size = H.block_size(b);
      const double* block = H.BlockValues(H.DiagonalBlockIndex(b));
      for (int k = 0; k < size; ++k) {
        const int64_t j = H.block_offset(b) + k;
        // NaN (0 * inf on a manifold) compares false: moving.
        moving[j] =
            !(std::sqrt(std::max(block[k * size + k], 0.0)) * largest[j] <=
              rounding);
      }
    }
    return moving;
  }

  Eigen::VectorXd largest_;
  std::vector<bool> moving_;
};

void NormalEquationsSolver::UpdateScaling(const BlockSparseSymmetricMatrix& H,
                                          int64_t n, bool first,
                                          Eigen::VectorXd* scaling) {
  if (first) {
    scaling->setZero(n);
    if (options_.lm_scaling == LmScaling::kJacobi) {
      jacobi_floor_.resize(n);
      for (int b = 0; b < H.num_block_rows(); ++b) {
        const int size = H.block_size(b);
        const double* block = H.BlockValues(H.DiagonalBlockIndex(b));
        for (int k = 0; k < size; ++k) {
          const double column =
              1.0 + std::sqrt(std::max(block[k * size + k], 0.0));
          jacobi_floor_[H.block_offset(b) + k] =
              options_.lm_min_diagonal * column * column;
        }
      }
    }
  }
  for (int b = 0; b < H.num_block_rows(); ++b) {
    const int size = H.block_size(b);
    const double* block = H.BlockValues(H.DiagonalBlockIndex(b));
    for (int k = 0; k < size; ++k) {
      const int64_t i = H.block_offset(b) + k;
      double& d = (*scaling)[i];
      const double h = std::clamp(block[k * size + k], options_.lm_min_diagonal,
                                  options_.lm_max_diagonal);
      switch (options_.lm_scaling) {
        case LmScaling::kJacobi:
          d = std::clamp(block[k * size + k], jacobi_floor_[i],
                         std::max(jacobi_floor_[i], options_.lm_max_diagonal));
          break;
        case LmScaling::kMarquardt:
          d = h;
          break;
        case LmScaling::kMinpack:
          d = std::max(d, h);
          break;
        case LmScaling::kIdentity:
          d = 1.0;
          break;
      }
    }
  }
}

bool NormalEquationsSolver::GeodesicAcceleration(
    const NllsEvaluator& evaluator, const BlockSparseSymmetricMatrix& H,
    const WeightedJacobian& jacobian, const Eigen::VectorXd& diagonal,
    const std::vector<double>& state, const Eigen::VectorXd& residuals,
    const Eigen::VectorXd& velocity, Eigen::VectorXd* acceleration,
    int* linear_iterations) {
  // r_vv ~ (2/h) ((r(x + h v) - r(x)) / h - J v), Transtrum & Sethna eq. 15.
  const double h = options_.lm_geodesic_step;
  Eigen::VectorXd shifted;
  evaluator.SetStatePlus(state, h * velocity);
  const bool finite = evaluator.Residuals(&shifted);
  evaluator.SetState(state);
  if (!finite) return false;
  Eigen::VectorXd Jv(evaluator.NumResiduals());
  evaluator.MultiplyJ(jacobian, velocity.data(), Jv.data());
  const Eigen::VectorXd r_vv = (2.0 / h) * ((shifted - residuals) / h - Jv);
  Eigen::VectorXd rhs(velocity.size());
  evaluator.MultiplyJt(jacobian, r_vv.data(), rhs.data());
  rhs = -rhs;
  std::string message;
  return SolveLinear(evaluator, H, jacobian, diagonal, rhs, acceleration,
                     linear_iterations, &message);
}

SolverSummary NormalEquationsSolver::Solve(NllsProblem* problem) {
  const bool lm = options_.type == SolverType::kLevenbergMarquardt;
  const bool dogleg = lm && options_.trust_region == TrustRegion::kDogleg;
  const bool matrix_free =
      options_.linear == LinearSolverType::kPcg && options_.pcg_matrix_free;
  SolverSummary summary;
  summary.solver = options_.Name();
  const Timer total;
  const bool geodesic = lm && !dogleg && options_.lm_geodesic_acceleration &&
                        IsPlainLeastSquares(*problem, options_);
  const bool geodesic_off_by_loss =
      lm && !dogleg && options_.lm_geodesic_acceleration && !geodesic;
  const bool guard_evaporation = lm && options_.lm_reject_evaporating_steps &&
                                 IsPlainLeastSquares(*problem, options_);
  const bool store_jacobian = matrix_free || geodesic;
  const NllsEvaluator evaluator(problem, options_.num_threads,
                                options_.override_loss
                                    ? std::optional<RobustLoss>(options_.loss)
                                    : std::nullopt);
  BlockSparseSymmetricMatrix H = evaluator.CreateHessian();
  WeightedJacobian jacobian;
  Eigen::VectorXd gradient;
  Eigen::VectorXd residuals;
  Eigen::VectorXd scaling;
  double cost = 0.0;
  bool first_linearization = true;
  auto linearize = [&]() {
    if (!evaluator.Linearize(&cost, &gradient, &H, matrix_free,
                             store_jacobian ? &jacobian : nullptr)) {
      return false;
    }
    if (geodesic && !evaluator.Residuals(&residuals)) return false;
    if (lm) {
      UpdateScaling(H, evaluator.NumEffectiveParameters(), first_linearization,
                    &scaling);
    }
    first_linearization = false;
    return true;
  };
  if (!linearize()) {
    summary.termination = TerminationType::kFailure;
    summary.message = "initial cost or gradient is not finite";
    summary.total_time_s = total.ElapsedSeconds();
    return summary;
  }
  summary.initial_cost = cost;
  summary.final_cost = cost;
  IterationSummary start;
  start.cost = cost;
  start.gradient_max_norm =
      gradient.size() > 0 ? gradient.lpNorm<Eigen::Infinity>() : 0.0;
  start.time_s = total.ElapsedSeconds();
  start.cumulative_time_s = start.time_s;
  summary.per_iteration.push_back(start);

  std::vector<double> state = evaluator.GetState();
  EvaporationGuard evaporation;
  if (guard_evaporation) evaporation.Accept(evaluator, state, H, cost);
  int num_evaporating_steps = 0;
  double lambda = options_.lm_initial_lambda;
  double nu = 2.0;
  double radius = options_.trust_region_initial_radius;
  // Dogleg: the Gauss-Newton and Cauchy steps of the current point, kept
  // while rejected steps shrink the radius.
  bool have_dogleg_steps = false;
  Eigen::VectorXd gauss_newton_step;
  Eigen::VectorXd cauchy_step;
  summary.termination = TerminationType::kNoConvergence;
  summary.message = "reached solver.max_iterations = " +
                    std::to_string(options_.max_iterations);
  Eigen::VectorXd diagonal;
  Eigen::VectorXd delta;
  Eigen::VectorXd H_delta;
  Eigen::VectorXd acceleration;
  int num_acceleration_rejections = 0;
  for (int iteration = 1; iteration <= options_.max_iterations; ++iteration) {
    const Timer timer;
    const double gradient_max_norm =
        gradient.size() > 0 ? gradient.lpNorm<Eigen::Infinity>() : 0.0;
    if (gradient_max_norm <= options_.gradient_tolerance) {
      summary.termination = TerminationType::kConvergence;
      summary.message = Format("gradient tolerance: max |g| = %.3e <= %.3e",
                               gradient_max_norm, options_.gradient_tolerance);
      break;
    }
    IterationSummary record;
    record.iteration = iteration;
    record.lambda = lm && !dogleg ? lambda : 0.0;
    std::string message;
    int linear_iterations = 0;
    bool solved = true;
    if (dogleg) {
      if (!have_dogleg_steps) {
        // Gauss-Newton step; a singular H gets a small Levenberg-Marquardt
        // regularisation, raised until the factorisation succeeds.
        diagonal.resize(0);
        solved = SolveLinear(evaluator, H, jacobian, diagonal, -gradient,
                             &gauss_newton_step, &linear_iterations, &message);
        for (double mu = 1e-12; !solved && mu <= 1e4; mu *= 100.0) {
          diagonal = mu * scaling;
          solved =
              SolveLinear(evaluator, H, jacobian, diagonal, -gradient,
                          &gauss_newton_step, &linear_iterations, &message);
        }
        // Cauchy point: the model minimum along -D^-1 g.
        const Eigen::VectorXd direction =
            -(gradient.array() / scaling.array()).matrix();
        MultiplyH(evaluator, H, jacobian, direction, &H_delta);
        const double curvature = direction.dot(H_delta);
        const double descent = -gradient.dot(direction);
        // No curvature (H = 0 along it): unbounded, cut at the radius.
        cauchy_step =
            curvature > 0.0
                ? Eigen::VectorXd((descent / curvature) * direction)
                : Eigen::VectorXd(
                      direction *
                      (1e150 /
                       std::max(ScaledNorm(scaling, direction), 1e-150)));
        have_dogleg_steps = solved;
      }
      if (solved) {
        const double gn_norm = ScaledNorm(scaling, gauss_newton_step);
        const double cauchy_norm = ScaledNorm(scaling, cauchy_step);
        if (gn_norm <= radius) {
          delta = gauss_newton_step;
        } else if (cauchy_norm >= radius) {
          delta = (radius / cauchy_norm) * cauchy_step;
        } else {
          // The point on the segment Cauchy -> Gauss-Newton at the radius:
          // |c + beta (gn - c)|_D = radius.
          const Eigen::VectorXd diff = gauss_newton_step - cauchy_step;
          const double a = (scaling.array() * diff.array().square()).sum();
          const double b =
              2.0 *
              (scaling.array() * diff.array() * cauchy_step.array()).sum();
          const double c = cauchy_norm * cauchy_norm - radius * radius;
          const double beta =
              (-b + std::sqrt(std::max(b * b - 4.0 * a * c, 0.0))) / (2.0 * a);
          delta = cauchy_step + beta * diff;
        }
      }
    } else {
      if (lm) {
        diagonal = lambda * scaling;
      } else {
        diagonal.resize(0);
      }
      solved = SolveLinear(evaluator, H, jacobian, diagonal, -gradient, &delta,
                           &linear_iterations, &message);
    }
    record.linear_iterations = linear_iterations;
    summary.total_linear_iterations += linear_iterations;
    summary.iterations = iteration;
    // A rejected step: lambda up (LM) or the radius down (dogleg).
    auto reject = [&](double step_scaled_norm) {
      if (dogleg) {
        radius = 0.25 * std::min(radius, step_scaled_norm);
        return;
      }
      switch (options_.lm_damping_update) {
        case LmDampingUpdate::kNielsen:
          lambda *= nu;
          nu *= 2.0;
          break;
        case LmDampingUpdate::kMarquardt:
          lambda *= 10.0;
          break;
        case LmDampingUpdate::kDelayedGratification:
          lambda *= 2.0;
          break;
      }
      lambda = std::max(lambda, kMinLambda);
    };
    if (!solved) {
      if (!lm || dogleg) {
        summary.termination = TerminationType::kFailure;
        summary.message = "linear solver failed: " + message;
        break;
      }
      record.step_accepted = false;
      record.cost = cost;
      reject(0.0);
    } else {
      bool acceleration_ok = true;
      if (geodesic) {
        int acceleration_iterations = 0;
        acceleration_ok = GeodesicAcceleration(
            evaluator, H, jacobian, diagonal, state, residuals, delta,
            &acceleration, &acceleration_iterations);
        record.linear_iterations += acceleration_iterations;
        summary.total_linear_iterations += acceleration_iterations;
        if (acceleration_ok) {
          const double ratio = 2.0 * ScaledNorm(scaling, acceleration) /
                               std::max(ScaledNorm(scaling, delta), 1e-300);
          acceleration_ok = ratio <= options_.lm_geodesic_max_ratio;
        }
      }
      if (geodesic && acceleration_ok) delta += 0.5 * acceleration;
      record.step_norm = delta.norm();
      const double x_norm = NllsEvaluator::StateNorm(state);
      if (record.step_norm <= options_.parameter_tolerance *
                                  (x_norm + options_.parameter_tolerance)) {
        summary.termination = TerminationType::kConvergence;
        summary.message =
            Format("parameter tolerance: |step| = %.3e, |x| = %.3e",
                   record.step_norm, x_norm);
        record.cost = cost;
        record.gradient_max_norm = gradient_max_norm;
        record.time_s = timer.ElapsedSeconds();
        record.cumulative_time_s = total.ElapsedSeconds();
        summary.per_iteration.push_back(record);
        break;
      }
      bool accept = acceleration_ok;
      double rho = 0.0;
      const double cost_before_step = cost;
      // Gauss-Newton accepts every finite step, so it linearises at the new
      // point at once (the cost comes with it) instead of evaluating the
      // cost first and then linearising.
      bool linearized = false;
      if (!acceleration_ok) ++num_acceleration_rejections;
      if (accept) {
        evaluator.SetStatePlus(state, delta);
        double new_cost = 0.0;
        bool finite = false;
        if (lm) {
          finite = evaluator.Cost(&new_cost);
        } else {
          finite = linearized = linearize();
          if (!finite) cost = cost_before_step;
        }
        accept = finite;
        if (!finite) {
          // NaN guard: never move to a point whose cost is not finite.
          record.step_non_finite = true;
          ++summary.num_non_finite_steps;
        }
        if (finite && lm) {
          MultiplyH(evaluator, H, jacobian, delta, &H_delta);
          const double model_decrease =
              -gradient.dot(delta) - 0.5 * delta.dot(H_delta);
          rho = (cost - new_cost) / model_decrease;
          accept =
              model_decrease > 0.0 && rho > options_.lm_min_relative_decrease;
        }
        if (accept && guard_evaporation) {
          // Linearised at the trial point now; kept when the step is taken.
          const Eigen::VectorXd kept_scaling = scaling;
          linearized = linearize();
          if (linearized && evaporation.Evaporates(
                                evaluator, evaluator.GetState(), H, cost)) {
            accept = false;
            linearized = false;
            ++num_evaporating_steps;
            evaluator.SetState(state);
            CHECK(linearize()) << "the current point linearised before";
            scaling = kept_scaling;
          }
        }
      }
      if (accept && lm) {
        if (dogleg) {
          const double step_scaled_norm = ScaledNorm(scaling, delta);
          if (rho < 0.25) {
            radius = 0.25 * std::min(radius, step_scaled_norm);
          } else if (rho > 0.75) {
            radius = std::max(radius, 3.0 * step_scaled_norm);
          }
          have_dogleg_steps = false;
        } else {
          switch (options_.lm_damping_update) {
            case LmDampingUpdate::kNielsen: {
              const double t = 2.0 * rho - 1.0;
              lambda *= std::max(1.0 / 3.0, 1.0 - t * t * t);
              nu = 2.0;
              break;
            }
            case LmDampingUpdate::kMarquardt:
              lambda /= 10.0;
              break;
            case LmDampingUpdate::kDelayedGratification:
              lambda /= 3.0;
              break;
          }
          lambda = std::max(lambda, kMinLambda);
        }
      }
      if (!accept) {
        evaluator.SetState(state);
        record.step_accepted = false;
        record.cost = cost;
        if (!lm) {
          summary.termination = TerminationType::kFailure;
          summary.message = "step gave a non-finite cost and was rejected";
          record.time_s = timer.ElapsedSeconds();
          record.cumulative_time_s = total.ElapsedSeconds();
          summary.per_iteration.push_back(record);
          break;
        }
        reject(dogleg ? ScaledNorm(scaling, delta) : 0.0);
      } else {
        const double old_cost = cost_before_step;
        state = evaluator.GetState();
        if (!linearized && !linearize()) {
          // Cost was finite, so only the gradient can be: treat as failure.
          summary.termination = TerminationType::kFailure;
          summary.message = "gradient is not finite at the accepted point";
          break;
        }
        if (guard_evaporation) evaporation.Accept(evaluator, state, H, cost);
        record.cost = cost;
        record.gradient_max_norm = gradient.lpNorm<Eigen::Infinity>();
        record.time_s = timer.ElapsedSeconds();
        record.cumulative_time_s = total.ElapsedSeconds();
        summary.per_iteration.push_back(record);
        if (std::abs(old_cost - cost) <=
            options_.function_tolerance * old_cost) {
          summary.termination = TerminationType::kConvergence;
          summary.message =
              Format("function tolerance: |dcost| / cost = %.3e <= %.3e",
                     std::abs(old_cost - cost) / std::max(old_cost, 1e-300),
                     options_.function_tolerance);
          break;
        }
        continue;
      }
    }
    const double x_norm = NllsEvaluator::StateNorm(state);
    const bool stalled =
        dogleg ? radius <= options_.parameter_tolerance *
                               (x_norm + options_.parameter_tolerance)
               : lm && lambda > 1e32;
    if (stalled) {
      summary.termination = TerminationType::kConvergence;
      summary.message =
          dogleg ? Format(
                       "trust region radius %.3e below the parameter "
                       "tolerance (|x| = %.3e): no decrease possible",
                       radius, x_norm)
                 : "lambda exceeded 1e32: no decrease possible";
      record.time_s = timer.ElapsedSeconds();
      record.cumulative_time_s = total.ElapsedSeconds();
      record.gradient_max_norm = gradient_max_norm;
      summary.per_iteration.push_back(record);
      break;
    }
    record.gradient_max_norm = gradient_max_norm;
    record.time_s = timer.ElapsedSeconds();
    record.cumulative_time_s = total.ElapsedSeconds();
    summary.per_iteration.push_back(record);
  }
  evaluator.SetState(state);
  summary.final_cost = cost;
  if (summary.num_non_finite_steps > 0) {
    summary.message += "; " + std::to_string(summary.num_non_finite_steps) +
                       " step(s) with non-finite cost rejected";
  }
  if (num_acceleration_rejections > 0) {
    summary.message += "; " + std::to_string(num_acceleration_rejections) +
                       " step(s) rejected by the geodesic acceleration ratio";
  }
  if (num_evaporating_steps > 0) {
    summary.message += "; " + std::to_string(num_evaporating_steps) +
                       " step(s) rejected: a parameter would have stopped "
                       "moving the residuals (evaporated)";
  }
  if (geodesic_off_by_loss) {
    summary.message +=
        "; geodesic acceleration off: it needs plain least squares (a "
        "robust loss is set)";
  }
  summary.total_time_s = total.ElapsedSeconds();
  return summary;
}

}  // namespace

std::unique_ptr<NllsSolver> CreateNormalEquationsSolver(
    const SolverOptions& options) {
  return std::make_unique<NormalEquationsSolver>(options);
}

}  // namespace internal
}  // namespace bundle
