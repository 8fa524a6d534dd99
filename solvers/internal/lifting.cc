// Robust estimation by lifting (Zach, "Robust Bundle Adjustment Revisited",
// ECCV 2014), beside IRLS: a robust kernel is written as its half-quadratic
// form rho(s) = min_omega (omega s + kappa(omega)) and the confidence
// weight sqrt(omega) = w becomes a variable of the least-squares problem:
//   0.5 rho(s)  ->  0.5 (w^2 s + c(w)^2),   c(w)^2 = kappa(w^2),
// so Gauss-Newton / LM move poses and weights together instead of fixing
// the weights at each linearisation. c is the signed root (sign(w - 1)
// sqrt(kappa)), smooth through kappa's double root at w = 1:
//   cauchy: kappa = a^2 (w^2 - 1 - log w^2)      (w > 0)
//   tukey:  kappa = a^2/3 (1 - 3 w^2 + 2 |w|^3),
//           c = a (|w| - 1) sqrt((2|w| + 1)/3)
// Minimising over w gives back a^2 log(1 + s/a^2) and Tukey's biweight.
// One weight per block, started at the IRLS weight sqrt(rho'(s)). Huber
// (convex, where IRLS is already safe) and l2 blocks keep IRLS in the same
// solve, and so do blocks with LossScope::kPerResidual (the dense pixels):
// one weight per row in the block's weight block would make its H block
// and the block pairs of the evaluator quadratic in the rows (a dense pair
// of a few thousand pixels: millions of entries), and splitting the rows
// into terms of their own would evaluate the whole block once per row.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "libbundle/util/timer.h"
#include "solvers/internal/minimizers.h"
#include "solvers/nlls_evaluator.h"

namespace bundle {
namespace internal {
namespace {

bool IsLifted(LossType type) {
  return type == LossType::kCauchy || type == LossType::kTukey;
}

// c(w) and dc/dw of the kernels above.
void LiftedPenalty(const RobustLoss& loss, double w, double* c,
                   double* c_prime) {
  const double a = loss.scale;
  if (loss.type == LossType::kTukey) {
    // Even in w (kappa of |w|), so a step below 0 stays finite; dc/dw = 0
    // at w = 0 from both sides.
    const double t = std::abs(w);
    const double root = std::sqrt((2.0 * t + 1.0) / 3.0);
    *c = a * (t - 1.0) * root;
    *c_prime = (w < 0.0 ? -1.0 : 1.0) * a * (root + (t - 1.0) / (3.0 * root));
    return;
  }
  // Cauchy; near w = 1 kappa = 2 a^2 (w - 1)^2 + O((w - 1)^3).
  const double e = w - 1.0;
  if (std::abs(e) < 1e-6) {
    *c = std::sqrt(2.0) * a * e;
    *c_prime = std::sqrt(2.0) * a;
    return;
  }
  const double kappa = a * a * (w * w - 1.0 - std::log(w * w));
  const double root = std::sqrt(kappa);
  const double sign = e > 0.0 ? 1.0 : -1.0;
  *c = sign * root;
  *c_prime = sign * a * a * (2.0 * w - 2.0 / w) / (2.0 * root);
}

// Forwards to a term the caller keeps alive (the original problem's).
class BorrowedTerm final : public ResidualTerm {
 public:
  explicit BorrowedTerm(const ResidualTerm* term) : term_(term) {}
  int NumResiduals() const override { return term_->NumResiduals(); }
  bool Evaluate(const double* const* parameters, double* residuals,
                double* const* jacobians) const override {
    return term_->Evaluate(parameters, residuals, jacobians);
  }
  int FactorRank() const override { return term_->FactorRank(); }
  bool EvaluateFactored(const double* const* parameters, double* residuals,
                        double* U, double* const* factors) const override {
    return term_->EvaluateFactored(parameters, residuals, U, factors);
  }

 private:
  const ResidualTerm* term_;
};

// [w_i r_i; c(w_j)] over the term's blocks plus a last block of weights.
class LiftedTerm final : public ResidualTerm {
 public:
  LiftedTerm(const ResidualTerm* term, std::vector<int> tangent_sizes,
             const RobustLoss& loss, bool per_row)
      : term_(term),
        tangent_sizes_(std::move(tangent_sizes)),
        loss_(loss),
        per_row_(per_row),
        m_(term->NumResiduals()) {}
  int NumWeights() const { return per_row_ ? m_ : 1; }
  int NumResiduals() const override { return m_ + NumWeights(); }
  bool Evaluate(const double* const* parameters, double* residuals,
                double* const* jacobians) const override {
    const int num_blocks = static_cast<int>(tangent_sizes_.size());
    const double* w = parameters[num_blocks];
    std::vector<double> r(m_);
    std::vector<std::vector<double>> inner(num_blocks);
    std::vector<double*> inner_pointers(num_blocks, nullptr);
    const bool any = jacobians != nullptr;
    if (any) {
      for (int b = 0; b < num_blocks; ++b) {
        if (jacobians[b] == nullptr) continue;
        inner[b].resize(static_cast<size_t>(m_) * tangent_sizes_[b]);
        inner_pointers[b] = inner[b].data();
      }
    }
    if (!term_->Evaluate(parameters, r.data(),
                         any ? inner_pointers.data() : nullptr)) {
      return false;
    }
    auto weight_of_row = [&](int i) { return per_row_ ? w[i] : w[0]; };
    for (int i = 0; i < m_; ++i) residuals[i] = weight_of_row(i) * r[i];
    const int q = NumWeights();
    std::vector<double> c_prime(q);
    for (int j = 0; j < q; ++j) {
      LiftedPenalty(loss_, w[j], &residuals[m_ + j], &c_prime[j]);
    }
    if (!any) return true;
    for (int b = 0; b < num_blocks; ++b) {
      if (jacobians[b] == nullptr) continue;
      const int t = tangent_sizes_[b];
      double* J = jacobians[b];
      for (int i = 0; i < m_; ++i) {
        for (int e = 0; e < t; ++e) {
          J[i * t + e] = weight_of_row(i) * inner[b][i * t + e];
        }
      }
      for (int i = m_; i < m_ + q; ++i) {
        for (int e = 0; e < t; ++e) J[i * t + e] = 0.0;
      }
    }
    if (double* J_w = jacobians[num_blocks]; J_w != nullptr) {
      for (int i = 0; i < (m_ + q) * q; ++i) J_w[i] = 0.0;
      for (int i = 0; i < m_; ++i) J_w[i * q + (per_row_ ? i : 0)] = r[i];
      for (int j = 0; j < q; ++j) J_w[(m_ + j) * q + j] = c_prime[j];
    }
    return true;
  }

 private:
  const ResidualTerm* term_;
  std::vector<int> tangent_sizes_;
  RobustLoss loss_;
  bool per_row_;
  int m_;
};

class LiftingSolver final : public NllsSolver {
 public:
  explicit LiftingSolver(const SolverOptions& options) : options_(options) {}
  SolverSummary Solve(NllsProblem* problem) override;

 private:
  const SolverOptions options_;
};

SolverSummary LiftingSolver::Solve(NllsProblem* problem) {
  const Timer total;
  const std::optional<RobustLoss> override_loss =
      options_.override_loss ? std::optional<RobustLoss>(options_.loss)
                             : std::nullopt;
  // The lifted problem: the same parameter blocks, a weight block per
  // lifted residual block.
  NllsProblem lifted;
  for (int b = 0; b < problem->NumParameterBlocks(); ++b) {
    const auto& block = problem->parameter_block(b);
    lifted.AddParameterBlock(block.values, block.size, block.manifold);
    lifted.SetParameterBlockConstant(b, block.constant);
  }
  std::vector<std::unique_ptr<std::vector<double>>> weights;
  int num_lifted = 0;
  for (int k = 0; k < problem->NumResidualBlocks(); ++k) {
    const auto& term = problem->residual_block(k);
    const RobustLoss& loss = override_loss ? *override_loss : term.loss;
    if (!IsLifted(loss.type) || term.loss_scope == LossScope::kPerResidual) {
      lifted.AddResidualBlock(std::make_unique<BorrowedTerm>(term.term.get()),
                              term.blocks, term.weight, loss, term.loss_scope);
      continue;
    }
    ++num_lifted;
    const int m = term.term->NumResiduals();
    const bool per_row = term.loss_scope == LossScope::kPerResidual;
    std::vector<const double*> parameters;
    std::vector<int> tangent_sizes;
    for (int b : term.blocks) {
      parameters.push_back(problem->parameter_block(b).values);
      tangent_sizes.push_back(problem->parameter_block(b).tangent_size);
    }
    std::vector<double> r(m);
    weights.push_back(std::make_unique<std::vector<double>>(per_row ? m : 1));
    std::vector<double>& w = *weights.back();
    if (!term.term->Evaluate(parameters.data(), r.data(), nullptr)) {
      std::fill(w.begin(), w.end(), 1.0);
    } else {
      auto irls_weight = [&](double s) {
        double rho[3];
        loss.Evaluate(s, rho);
        return std::sqrt(std::max(rho[1], 0.0));
      };
      if (per_row) {
        for (int i = 0; i < m; ++i) w[i] = irls_weight(r[i] * r[i]);
      } else {
        double s = 0.0;
        for (double v : r) s += v * v;
        w[0] = irls_weight(s);
      }
    }
    std::vector<int> blocks = term.blocks;
    blocks.push_back(
        lifted.AddParameterBlock(w.data(), static_cast<int>(w.size())));
    lifted.AddResidualBlock(std::make_unique<LiftedTerm>(
                                term.term.get(), tangent_sizes, loss, per_row),
                            std::move(blocks), term.weight);
  }
  SolverOptions inner = options_;
  inner.robust = RobustStrategy::kIrls;
  inner.override_loss = false;
  SolverSummary summary =
      internal::CreateNormalEquationsSolver(inner)->Solve(&lifted);
  // Report the robust cost of the original problem, not the lifted one.
  const NllsEvaluator evaluator(problem, options_.num_threads, override_loss);
  double cost = 0.0;
  if (evaluator.Cost(&cost)) summary.final_cost = cost;
  summary.solver = options_.Name();
  summary.message += "; lifted " + std::to_string(num_lifted) +
                     " robust block(s) (per-iteration costs are the lifted "
                     "cost, initial and final the robust cost)";
  summary.total_time_s = total.ElapsedSeconds();
  return summary;
}

}  // namespace

std::unique_ptr<NllsSolver> CreateLiftingSolver(const SolverOptions& options) {
  return std::make_unique<LiftingSolver>(options);
}

}  // namespace internal
}  // namespace bundle
