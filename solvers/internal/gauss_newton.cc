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

// One Solve() of NormalEquationsSolver: the iteration state of
// Gauss-Newton, Levenberg-Marquardt or dogleg on the normal equations, with
// one method per part of an iteration: the step (ComputeStep, and geodesic
// acceleration), the trial evaluation and acceptance test (TryStep), the
// damping / trust-region update (OnAccepted, OnRejected) and the
// termination tests.
class NormalEquationsMinimizer {
 public:
  // `cholmod` and `pcg_scratch` are the solver's, reused across solves.
  NormalEquationsMinimizer(const SolverOptions& options, NllsProblem* problem,
                           CholmodSolver* cholmod, PcgScratch* pcg_scratch);

  SolverSummary Run();

 private:
  // How a step that was computed ended.
  enum class StepEnd {
    kAccepted,  // moved to the trial point (its record pushed)
    kRejected,  // stayed; the damping / radius was updated
    kStop,      // the solve ends (summary termination set)
  };

  // The first linearisation and the initial record; false when the initial
  // point is not finite (summary says so).
  bool Start();
  // One outer iteration; false when the solve ends.
  bool Iterate(int iteration);
  // Back at the best point; the message gets the counts of rejected steps.
  void Finish();

  // Cost, gradient, H (and the Jacobian, residuals and LM scaling where
  // used) at the evaluator's current state.
  bool Linearize();
  // The damping / trust-region scaling d from diag(H) (lm_scaling); `first`
  // starts the running maximum of kMinpack and the kJacobi floor.
  void UpdateScaling(bool first);

  // Solves (H + diag(d)) x = rhs with the configured linear solver.
  bool SolveLinear(const Eigen::VectorXd& diagonal, const Eigen::VectorXd& rhs,
                   Eigen::VectorXd* x, int* iterations, std::string* message);
  // H x (without damping), for the model decrease and the Cauchy point.
  void MultiplyH(const Eigen::VectorXd& x, Eigen::VectorXd* y) const;

  // delta_ for this iteration: the damped (LM) or undamped (GN) step, or
  // the dogleg point. False when the linear solver failed.
  bool ComputeStep(int* linear_iterations, std::string* message);
  // The Gauss-Newton and Cauchy steps of the current point (dogleg).
  bool ComputeDoglegSteps(int* linear_iterations, std::string* message);
  // The dogleg point of those two steps in the current radius.
  void SelectDoglegStep();
  // Geodesic acceleration (when on): adds half the acceleration to delta_
  // unless it fails or its ratio test does; false then.
  bool AccelerateStep(IterationSummary* record);
  // The acceleration of the step delta_ at state_ (Transtrum & Sethna);
  // false when the shifted residuals are not finite or the solve fails.
  bool GeodesicAcceleration(int* linear_iterations);

  // Tests, accepts or rejects delta_ (its record complete when accepted or
  // stopping).
  StepEnd TryStep(double gradient_max_norm, const Timer& timer,
                  IterationSummary* record);
  // Moves the evaluator to the trial point and decides acceptance: a finite
  // cost, for LM the gain ratio, and no evaporating parameter. `rho` the
  // gain ratio (LM), `linearized` whether H is now that of the trial point.
  bool EvaluateTrialStep(double cost_before_step, IterationSummary* record,
                         double* rho, bool* linearized);
  // Linearises at the trial point; true, back at the current point with its
  // linearisation and scaling, when a parameter evaporates there.
  bool TrialEvaporates(bool* linearized);
  // The accepted trial point becomes the current one.
  StepEnd AcceptStep(double cost_before_step, bool linearized,
                     const Timer& timer, IterationSummary* record);
  // Damping / radius after an accepted (gain ratio rho) or rejected step.
  void OnAccepted(double rho);
  void OnRejected(double step_scaled_norm);

  // Termination tests; each sets the summary's termination when it fires.
  bool GradientConverged(double gradient_max_norm);
  bool ParameterConverged(double step_norm, double x_norm);
  bool FunctionConverged(double old_cost);
  bool Stalled();
  void Stop(TerminationType termination, const std::string& message);
  // Times `record` and appends it to the summary.
  void Push(const Timer& timer, IterationSummary* record);

  const SolverOptions& options_;
  CholmodSolver* const cholmod_;
  PcgScratch* const pcg_scratch_;
  const Timer total_;
  SolverSummary summary_;

  const bool lm_;
  const bool dogleg_;
  const bool matrix_free_;
  const bool geodesic_;
  const bool geodesic_off_by_loss_;
  const bool guard_evaporation_;
  const bool store_jacobian_;
  const NllsEvaluator evaluator_;

  // The linearisation of the point the evaluator is at.
  BlockSparseSymmetricMatrix H_;
  WeightedJacobian jacobian_;
  Eigen::VectorXd gradient_;
  Eigen::VectorXd residuals_;
  Eigen::VectorXd scaling_;
  Eigen::VectorXd jacobi_floor_;  // LmScaling::kJacobi, set at the start
  double cost_ = 0.0;
  bool first_linearization_ = true;

  // The current (last accepted) point and the damping / trust region.
  std::vector<double> state_;
  EvaporationGuard evaporation_;
  double lambda_ = 0.0;
  double nu_ = 2.0;
  double radius_ = 0.0;
  // Dogleg: the Gauss-Newton and Cauchy steps of the current point, kept
  // while rejected steps shrink the radius.
  bool have_dogleg_steps_ = false;
  Eigen::VectorXd gauss_newton_step_;
  Eigen::VectorXd cauchy_step_;

  // This iteration's damping diagonal, step and products.
  Eigen::VectorXd diagonal_;
  Eigen::VectorXd delta_;
  Eigen::VectorXd H_delta_;
  Eigen::VectorXd acceleration_;

  int num_acceleration_rejections_ = 0;
  int num_evaporating_steps_ = 0;
};

NormalEquationsMinimizer::NormalEquationsMinimizer(const SolverOptions& options,
                                                   NllsProblem* problem,
                                                   CholmodSolver* cholmod,
                                                   PcgScratch* pcg_scratch)
    : options_(options),
      cholmod_(cholmod),
      pcg_scratch_(pcg_scratch),
      lm_(options.type == SolverType::kLevenbergMarquardt),
      dogleg_(lm_ && options.trust_region == TrustRegion::kDogleg),
      matrix_free_(options.linear == LinearSolverType::kPcg &&
                   options.pcg_matrix_free),
      geodesic_(lm_ && !dogleg_ && options.lm_geodesic_acceleration &&
                IsPlainLeastSquares(*problem, options)),
      geodesic_off_by_loss_(lm_ && !dogleg_ &&
                            options.lm_geodesic_acceleration && !geodesic_),
      guard_evaporation_(lm_ && options.lm_reject_evaporating_steps &&
                         IsPlainLeastSquares(*problem, options)),
      store_jacobian_(matrix_free_ || geodesic_),
      evaluator_(problem, options.num_threads,
                 options.override_loss ? std::optional<RobustLoss>(options.loss)
                                       : std::nullopt),
      H_(evaluator_.CreateHessian()) {
  summary_.solver = options.Name();
}

SolverSummary NormalEquationsMinimizer::Run() {
  if (!Start()) {
    summary_.total_time_s = total_.ElapsedSeconds();
    return summary_;
  }
  for (int iteration = 1; iteration <= options_.max_iterations; ++iteration) {
    if (!Iterate(iteration)) break;
  }
  Finish();
  return summary_;
}

bool NormalEquationsMinimizer::Start() {
  if (!Linearize()) {
    summary_.termination = TerminationType::kFailure;
    summary_.message = "initial cost or gradient is not finite";
    return false;
  }
  summary_.initial_cost = cost_;
  summary_.final_cost = cost_;
  IterationSummary start;
  start.cost = cost_;
  start.gradient_max_norm =
      gradient_.size() > 0 ? gradient_.lpNorm<Eigen::Infinity>() : 0.0;
  start.time_s = total_.ElapsedSeconds();
  start.cumulative_time_s = start.time_s;
  summary_.per_iteration.push_back(start);

  state_ = evaluator_.GetState();
  if (guard_evaporation_) evaporation_.Accept(evaluator_, state_, H_, cost_);
  lambda_ = options_.lm_initial_lambda;
  nu_ = 2.0;
  radius_ = options_.trust_region_initial_radius;
  summary_.termination = TerminationType::kNoConvergence;
  summary_.message = "reached solver.max_iterations = " +
                     std::to_string(options_.max_iterations);
  return true;
}

bool NormalEquationsMinimizer::Iterate(int iteration) {
  const Timer timer;
  const double gradient_max_norm =
      gradient_.size() > 0 ? gradient_.lpNorm<Eigen::Infinity>() : 0.0;
  if (GradientConverged(gradient_max_norm)) return false;
  IterationSummary record;
  record.iteration = iteration;
  record.lambda = lm_ && !dogleg_ ? lambda_ : 0.0;
  std::string message;
  int linear_iterations = 0;
  const bool solved = ComputeStep(&linear_iterations, &message);
  record.linear_iterations = linear_iterations;
  summary_.total_linear_iterations += linear_iterations;
  summary_.iterations = iteration;
  if (!solved) {
    if (!lm_ || dogleg_) {
      Stop(TerminationType::kFailure, "linear solver failed: " + message);
      return false;
    }
    record.step_accepted = false;
    record.cost = cost_;
    OnRejected(0.0);
  } else {
    switch (TryStep(gradient_max_norm, timer, &record)) {
      case StepEnd::kAccepted:
        return true;
      case StepEnd::kStop:
        return false;
      case StepEnd::kRejected:
        break;
    }
  }
  const bool stalled = Stalled();
  record.gradient_max_norm = gradient_max_norm;
  Push(timer, &record);
  return !stalled;
}

void NormalEquationsMinimizer::Finish() {
  evaluator_.SetState(state_);
  summary_.final_cost = cost_;
  if (summary_.num_non_finite_steps > 0) {
    summary_.message += "; " + std::to_string(summary_.num_non_finite_steps) +
                        " step(s) with non-finite cost rejected";
  }
  if (num_acceleration_rejections_ > 0) {
    summary_.message += "; " + std::to_string(num_acceleration_rejections_) +
                        " step(s) rejected by the geodesic acceleration ratio";
  }
  if (num_evaporating_steps_ > 0) {
    summary_.message += "; " + std::to_string(num_evaporating_steps_) +
                        " step(s) rejected: a parameter would have stopped "
                        "moving the residuals (evaporated)";
  }
  if (geodesic_off_by_loss_) {
    summary_.message +=
        "; geodesic acceleration off: it needs plain least squares (a "
        "robust loss is set)";
  }
  summary_.total_time_s = total_.ElapsedSeconds();
}

bool NormalEquationsMinimizer::Linearize() {
  if (!evaluator_.Linearize(&cost_, &gradient_, &H_, matrix_free_,
                            store_jacobian_ ? &jacobian_ : nullptr)) {
    return false;
  }
  if (geodesic_ && !evaluator_.Residuals(&residuals_)) return false;
  if (lm_) UpdateScaling(first_linearization_);
  first_linearization_ = false;
  return true;
}

void NormalEquationsMinimizer::UpdateScaling(bool first) {
  const int64_t n = evaluator_.NumEffectiveParameters();
  if (first) {
    scaling_.setZero(n);
    if (options_.lm_scaling == LmScaling::kJacobi) {
      jacobi_floor_.resize(n);
      for (int b = 0; b < H_.num_block_rows(); ++b) {
        const int size = H_.block_size(b);
        const double* block = H_.BlockValues(H_.DiagonalBlockIndex(b));
        for (int k = 0; k < size; ++k) {
          const double column =
              1.0 + std::sqrt(std::max(block[k * size + k], 0.0));
          jacobi_floor_[H_.block_offset(b) + k] =
              options_.lm_min_diagonal * column * column;
        }
      }
    }
  }
  for (int b = 0; b < H_.num_block_rows(); ++b) {
    const int size = H_.block_size(b);
    const double* block = H_.BlockValues(H_.DiagonalBlockIndex(b));
    for (int k = 0; k < size; ++k) {
      const int64_t i = H_.block_offset(b) + k;
      double& d = scaling_[i];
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

bool NormalEquationsMinimizer::SolveLinear(const Eigen::VectorXd& diagonal,
                                           const Eigen::VectorXd& rhs,
                                           Eigen::VectorXd* x, int* iterations,
                                           std::string* message) {
  *iterations = 1;
  switch (options_.linear) {
    case LinearSolverType::kDense:
      return SolveDenseLdlt(H_, diagonal, rhs, x, message);
    case LinearSolverType::kCholmod:
      return cholmod_->Solve(H_, diagonal, rhs, x, message);
    case LinearSolverType::kPcg: {
      PcgOptions pcg;
      pcg.max_iterations = options_.pcg_max_iterations;
      pcg.relative_tolerance = options_.pcg_relative_tolerance;
      const BlockJacobiPreconditioner preconditioner(H_, diagonal,
                                                     evaluator_.num_threads());
      x->setZero(rhs.size());
      PcgSummary summary;
      if (options_.pcg_matrix_free) {
        const MatrixFreeOperator op(&evaluator_, &jacobian_, &diagonal);
        summary = SolvePcg(op, &preconditioner, rhs, pcg, pcg_scratch_, x);
      } else {
        const BlockSparseOperator op(&H_, &diagonal, evaluator_.num_threads());
        summary = SolvePcg(op, &preconditioner, rhs, pcg, pcg_scratch_, x);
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

void NormalEquationsMinimizer::MultiplyH(const Eigen::VectorXd& x,
                                         Eigen::VectorXd* y) const {
  y->resize(x.size());
  if (options_.linear == LinearSolverType::kPcg && options_.pcg_matrix_free) {
    evaluator_.MultiplyJtJ(jacobian_, x.data(), y->data());
  } else {
    H_.Multiply(x.data(), y->data(), nullptr, evaluator_.num_threads());
  }
}

bool NormalEquationsMinimizer::ComputeStep(int* linear_iterations,
                                           std::string* message) {
  if (dogleg_) {
    bool solved = true;
    if (!have_dogleg_steps_) {
      solved = ComputeDoglegSteps(linear_iterations, message);
      have_dogleg_steps_ = solved;
    }
    if (solved) SelectDoglegStep();
    return solved;
  }
  if (lm_) {
    diagonal_ = lambda_ * scaling_;
  } else {
    diagonal_.resize(0);
  }
  return SolveLinear(diagonal_, -gradient_, &delta_, linear_iterations,
                     message);
}

bool NormalEquationsMinimizer::ComputeDoglegSteps(int* linear_iterations,
                                                  std::string* message) {
  // Gauss-Newton step; a singular H gets a small Levenberg-Marquardt
  // regularisation, raised until the factorisation succeeds.
  diagonal_.resize(0);
  bool solved = SolveLinear(diagonal_, -gradient_, &gauss_newton_step_,
                            linear_iterations, message);
  for (double mu = 1e-12; !solved && mu <= 1e4; mu *= 100.0) {
    diagonal_ = mu * scaling_;
    solved = SolveLinear(diagonal_, -gradient_, &gauss_newton_step_,
                         linear_iterations, message);
  }
  // Cauchy point: the model minimum along -D^-1 g.
  const Eigen::VectorXd direction =
      -(gradient_.array() / scaling_.array()).matrix();
  MultiplyH(direction, &H_delta_);
  const double curvature = direction.dot(H_delta_);
  const double descent = -gradient_.dot(direction);
  // No curvature (H = 0 along it): unbounded, cut at the radius.
  cauchy_step_ =
      curvature > 0.0
          ? Eigen::VectorXd((descent / curvature) * direction)
          : Eigen::VectorXd(
                direction *
                (1e150 / std::max(ScaledNorm(scaling_, direction), 1e-150)));
  return solved;
}

void NormalEquationsMinimizer::SelectDoglegStep() {
  const double gn_norm = ScaledNorm(scaling_, gauss_newton_step_);
  const double cauchy_norm = ScaledNorm(scaling_, cauchy_step_);
  if (gn_norm <= radius_) {
    delta_ = gauss_newton_step_;
  } else if (cauchy_norm >= radius_) {
    delta_ = (radius_ / cauchy_norm) * cauchy_step_;
  } else {
    // The point on the segment Cauchy -> Gauss-Newton at the radius:
    // |c + beta (gn - c)|_D = radius.
    const Eigen::VectorXd diff = gauss_newton_step_ - cauchy_step_;
    const double a = (scaling_.array() * diff.array().square()).sum();
    const double b =
        2.0 * (scaling_.array() * diff.array() * cauchy_step_.array()).sum();
    const double c = cauchy_norm * cauchy_norm - radius_ * radius_;
    const double beta =
        (-b + std::sqrt(std::max(b * b - 4.0 * a * c, 0.0))) / (2.0 * a);
    delta_ = cauchy_step_ + beta * diff;
  }
}

bool NormalEquationsMinimizer::AccelerateStep(IterationSummary* record) {
  if (!geodesic_) return true;
  int acceleration_iterations = 0;
  bool acceleration_ok = GeodesicAcceleration(&acceleration_iterations);
  record->linear_iterations += acceleration_iterations;
  summary_.total_linear_iterations += acceleration_iterations;
  if (acceleration_ok) {
    const double ratio = 2.0 * ScaledNorm(scaling_, acceleration_) /
                         std::max(ScaledNorm(scaling_, delta_), 1e-300);
    acceleration_ok = ratio <= options_.lm_geodesic_max_ratio;
  }
  if (acceleration_ok) delta_ += 0.5 * acceleration_;
  return acceleration_ok;
}

bool NormalEquationsMinimizer::GeodesicAcceleration(int* linear_iterations) {
  // r_vv ~ (2/h) ((r(x + h v) - r(x)) / h - J v), Transtrum & Sethna eq. 15.
  const double h = options_.lm_geodesic_step;
  const Eigen::VectorXd& velocity = delta_;
  Eigen::VectorXd shifted;
  evaluator_.SetStatePlus(state_, h * velocity);
  const bool finite = evaluator_.Residuals(&shifted);
  evaluator_.SetState(state_);
  if (!finite) return false;
  Eigen::VectorXd Jv(evaluator_.NumResiduals());
  evaluator_.MultiplyJ(jacobian_, velocity.data(), Jv.data());
  const Eigen::VectorXd r_vv = (2.0 / h) * ((shifted - residuals_) / h - Jv);
  Eigen::VectorXd rhs(velocity.size());
  evaluator_.MultiplyJt(jacobian_, r_vv.data(), rhs.data());
  rhs = -rhs;
  std::string message;
  return SolveLinear(diagonal_, rhs, &acceleration_, linear_iterations,
                     &message);
}

NormalEquationsMinimizer::StepEnd NormalEquationsMinimizer::TryStep(
    double gradient_max_norm, const Timer& timer, IterationSummary* record) {
  const bool acceleration_ok = AccelerateStep(record);
  record->step_norm = delta_.norm();
  if (ParameterConverged(record->step_norm, NllsEvaluator::StateNorm(state_))) {
    record->cost = cost_;
    record->gradient_max_norm = gradient_max_norm;
    Push(timer, record);
    return StepEnd::kStop;
  }
  if (!acceleration_ok) ++num_acceleration_rejections_;
  const double cost_before_step = cost_;
  double rho = 0.0;
  bool linearized = false;
  const bool accept =
      acceleration_ok &&
      EvaluateTrialStep(cost_before_step, record, &rho, &linearized);
  if (accept) {
    if (lm_) OnAccepted(rho);
    return AcceptStep(cost_before_step, linearized, timer, record);
  }
  evaluator_.SetState(state_);
  record->step_accepted = false;
  record->cost = cost_;
  if (!lm_) {
    Stop(TerminationType::kFailure,
         "step gave a non-finite cost and was rejected");
    Push(timer, record);
    return StepEnd::kStop;
  }
  OnRejected(dogleg_ ? ScaledNorm(scaling_, delta_) : 0.0);
  return StepEnd::kRejected;
}

bool NormalEquationsMinimizer::EvaluateTrialStep(double cost_before_step,
                                                 IterationSummary* record,
                                                 double* rho,
                                                 bool* linearized) {
  evaluator_.SetStatePlus(state_, delta_);
  double new_cost = 0.0;
  bool finite = false;
  if (lm_) {
    finite = evaluator_.Cost(&new_cost);
  } else {
    // Gauss-Newton accepts every finite step, so it linearises at the new
    // point at once (the cost comes with it) instead of evaluating the
    // cost first and then linearising.
    finite = *linearized = Linearize();
    if (!finite) cost_ = cost_before_step;
  }
  if (!finite) {
    // NaN guard: never move to a point whose cost is not finite.
    record->step_non_finite = true;
    ++summary_.num_non_finite_steps;
    return false;
  }
  if (lm_) {
    MultiplyH(delta_, &H_delta_);
    const double model_decrease =
        -gradient_.dot(delta_) - 0.5 * delta_.dot(H_delta_);
    *rho = (cost_ - new_cost) / model_decrease;
    if (!(model_decrease > 0.0 && *rho > options_.lm_min_relative_decrease)) {
      return false;
    }
  }
  return !(guard_evaporation_ && TrialEvaporates(linearized));
}

bool NormalEquationsMinimizer::TrialEvaporates(bool* linearized) {
  // Linearised at the trial point now; kept when the step is taken.
  const Eigen::VectorXd kept_scaling = scaling_;
  *linearized = Linearize();
  if (!*linearized ||
      !evaporation_.Evaporates(evaluator_, evaluator_.GetState(), H_, cost_)) {
    return false;
  }
  *linearized = false;
  ++num_evaporating_steps_;
  evaluator_.SetState(state_);
  CHECK(Linearize()) << "the current point linearised before";
  scaling_ = kept_scaling;
  return true;
}

NormalEquationsMinimizer::StepEnd NormalEquationsMinimizer::AcceptStep(
    double cost_before_step, bool linearized, const Timer& timer,
    IterationSummary* record) {
  state_ = evaluator_.GetState();
  if (!linearized && !Linearize()) {
    // Cost was finite, so only the gradient can be: treat as failure.
    Stop(TerminationType::kFailure,
         "gradient is not finite at the accepted point");
    return StepEnd::kStop;
  }
  if (guard_evaporation_) evaporation_.Accept(evaluator_, state_, H_, cost_);
  record->cost = cost_;
  record->gradient_max_norm = gradient_.lpNorm<Eigen::Infinity>();
  Push(timer, record);
  return FunctionConverged(cost_before_step) ? StepEnd::kStop
                                             : StepEnd::kAccepted;
}

void NormalEquationsMinimizer::OnAccepted(double rho) {
  if (dogleg_) {
    const double step_scaled_norm = ScaledNorm(scaling_, delta_);
    if (rho < 0.25) {
      radius_ = 0.25 * std::min(radius_, step_scaled_norm);
    } else if (rho > 0.75) {
      radius_ = std::max(radius_, 3.0 * step_scaled_norm);
    }
    have_dogleg_steps_ = false;
    return;
  }
  switch (options_.lm_damping_update) {
    case LmDampingUpdate::kNielsen: {
      const double t = 2.0 * rho - 1.0;
      lambda_ *= std::max(1.0 / 3.0, 1.0 - t * t * t);
      nu_ = 2.0;
      break;
    }
    case LmDampingUpdate::kMarquardt:
      lambda_ /= 10.0;
      break;
    case LmDampingUpdate::kDelayedGratification:
      lambda_ /= 3.0;
      break;
  }
  lambda_ = std::max(lambda_, kMinLambda);
}

void NormalEquationsMinimizer::OnRejected(double step_scaled_norm) {
  if (dogleg_) {
    radius_ = 0.25 * std::min(radius_, step_scaled_norm);
    return;
  }
  switch (options_.lm_damping_update) {
    case LmDampingUpdate::kNielsen:
      lambda_ *= nu_;
      nu_ *= 2.0;
      break;
    case LmDampingUpdate::kMarquardt:
      lambda_ *= 10.0;
      break;
    case LmDampingUpdate::kDelayedGratification:
      lambda_ *= 2.0;
      break;
  }
  lambda_ = std::max(lambda_, kMinLambda);
}

// The comparisons are written as the tests that fire (<=), so a NaN never
// converges.
bool NormalEquationsMinimizer::GradientConverged(double gradient_max_norm) {
  const bool converged = gradient_max_norm <= options_.gradient_tolerance;
  if (converged) {
    Stop(TerminationType::kConvergence,
         Format("gradient tolerance: max |g| = %.3e <= %.3e", gradient_max_norm,
                options_.gradient_tolerance));
  }
  return converged;
}

bool NormalEquationsMinimizer::ParameterConverged(double step_norm,
                                                  double x_norm) {
  const bool converged =
      step_norm <=
      options_.parameter_tolerance * (x_norm + options_.parameter_tolerance);
  if (converged) {
    Stop(TerminationType::kConvergence,
         Format("parameter tolerance: |step| = %.3e, |x| = %.3e", step_norm,
                x_norm));
  }
  return converged;
}

bool NormalEquationsMinimizer::FunctionConverged(double old_cost) {
  const bool converged =
      std::abs(old_cost - cost_) <= options_.function_tolerance * old_cost;
  if (converged) {
    Stop(TerminationType::kConvergence,
         Format("function tolerance: |dcost| / cost = %.3e <= %.3e",
                std::abs(old_cost - cost_) / std::max(old_cost, 1e-300),
                options_.function_tolerance));
  }
  return converged;
}

// After a rejected step: no decrease is possible any more once the dogleg
// radius falls below the parameter tolerance or LM's lambda exceeds 1e32.
bool NormalEquationsMinimizer::Stalled() {
  const double x_norm = NllsEvaluator::StateNorm(state_);
  const bool stalled =
      dogleg_ ? radius_ <= options_.parameter_tolerance *
                               (x_norm + options_.parameter_tolerance)
              : lm_ && lambda_ > 1e32;
  if (stalled) {
    Stop(TerminationType::kConvergence,
         dogleg_ ? Format("trust region radius %.3e below the parameter "
                          "tolerance (|x| = %.3e): no decrease possible",
                          radius_, x_norm)
                 : "lambda exceeded 1e32: no decrease possible");
  }
  return stalled;
}

void NormalEquationsMinimizer::Stop(TerminationType termination,
                                    const std::string& message) {
  summary_.termination = termination;
  summary_.message = message;
}

void NormalEquationsMinimizer::Push(const Timer& timer,
                                    IterationSummary* record) {
  record->time_s = timer.ElapsedSeconds();
  record->cumulative_time_s = total_.ElapsedSeconds();
  summary_.per_iteration.push_back(*record);
}

// Gauss-Newton / Levenberg-Marquardt / dogleg behind the factory; keeps the
// linear solvers' state (CHOLMOD's symbolic analysis, PCG scratch) across
// solves.
class NormalEquationsSolver final : public NllsSolver {
 public:
  explicit NormalEquationsSolver(const SolverOptions& options)
      : options_(options) {}

  SolverSummary Solve(NllsProblem* problem) override {
    NormalEquationsMinimizer minimizer(options_, problem, &cholmod_,
                                       &pcg_scratch_);
    return minimizer.Run();
  }

 private:
  const SolverOptions options_;
  CholmodSolver cholmod_;
  PcgScratch pcg_scratch_;
};

}  // namespace

std::unique_ptr<NllsSolver> CreateNormalEquationsSolver(
    const SolverOptions& options) {
  return std::make_unique<NormalEquationsSolver>(options);
}

}  // namespace internal
}  // namespace bundle
