// The generic sparse nonlinear least-squares problem the hand-written solvers
// (and the Ceres adapter) minimise:
//   E(x) = sum_k 0.5 * weight_k * rho_k(|r_k(x_k1, x_k2, ...)|^2)
// over parameter blocks of any size, each optionally on a manifold, some
// held constant. A block whose loss scope is LossScope::kPerResidual applies
// its loss to each residual row on its own instead:
//   0.5 * weight_k * sum_m rho_k(r_km^2)
// so one block can hold many independent scalar residuals (all dense pixels
// of a frame pair) without a heap object per residual. The bundling problem
// (libbundle/bundling/problem/bundle_problem.h) and the NIST StRD fits
// (solvers/nist/nist.h) are two users.
//
// Ownership: the problem owns its terms and shares manifolds; it does NOT own
// the parameter values (double* the caller keeps alive), as in ceres::Problem.
#ifndef SOLVERS_NLLS_PROBLEM_H_
#define SOLVERS_NLLS_PROBLEM_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/manifold.h>

#include "solvers/robust_loss.h"

namespace bundle {

// A manifold for the hand-written solvers: x [+] delta with a tangent delta.
class Manifold {
 public:
  virtual ~Manifold() = default;
  virtual int AmbientSize() const = 0;
  virtual int TangentSize() const = 0;
  // x_plus = x [+] delta; x_plus does not alias x.
  virtual void Plus(const double* x, const double* delta,
                    double* x_plus) const = 0;
  // The matching Ceres manifold (caller owns), for the Ceres backend.
  virtual ceres::Manifold* CreateCeresManifold() const = 0;
};

// One residual block.
class ResidualTerm {
 public:
  virtual ~ResidualTerm() = default;
  virtual int NumResiduals() const = 0;
  // parameters[b]: the values of the term's b-th block. jacobians[b], when
  // non-null: row-major NumResiduals() x TangentSize(block b), the derivative
  // with respect to the block's tangent at delta = 0 (its ambient size when
  // the block has no manifold). Invalid data: zeros and true; false only for
  // numerical failure.
  virtual bool Evaluate(const double* const* parameters, double* residuals,
                        double* const* jacobians) const = 0;
  // Second derivatives of the residuals for Newton's method, when the term
  // has them (terms on blocks without manifolds only): `hessians` is
  // NumResiduals() x n x n, n the summed size of the term's blocks in block
  // order, hessians[(i * n + a) * n + b] = d^2 r_i / dx_a dx_b. false (the
  // default): the term has none, and Newton differentiates gradients.
  virtual bool EvaluateResidualHessians(const double* const* parameters,
                                        double* hessians) const {
    (void)parameters;
    (void)hessians;
    return false;
  }
  // Optional factored Jacobian, for blocks of many rows whose Jacobians
  // share one factor (the dense pair terms, residuals/dense_pair.h):
  //   J_b = U B_b   for every parameter block b of the term,
  // U NumResiduals() x FactorRank() and B_b FactorRank() x tangent size of
  // block b, both row-major. The evaluator then forms the normal equations
  // as B_a^T (U^T W U) B_b and the gradient as B_a^T (U^T W r): one
  // FactorRank()-sized update per row instead of one per pair of blocks.
  // 0 (the default): the term has no factored form.
  virtual int FactorRank() const { return 0; }
  // The residuals (as Evaluate), U (non-null) and every factor B_b
  // (factors[b], non-null, also for constant blocks) at `parameters`;
  // false only for numerical failure (or when FactorRank() is 0).
  virtual bool EvaluateFactored(const double* const* parameters,
                                double* residuals, double* U,
                                double* const* factors) const {
    (void)parameters;
    (void)residuals;
    (void)U;
    (void)factors;
    return false;
  }
  // An equal ceres::CostFunction over the ambient parameters (caller owns),
  // or nullptr when the term has none (the Ceres backend then refuses).
  virtual ceres::CostFunction* CreateCeresCostFunction() const {
    return nullptr;
  }
  // Residual `row` alone as a ceres::CostFunction (one residual, the same
  // parameter blocks; caller owns), or nullptr when the term has none. The
  // Ceres backend needs it for blocks with LossScope::kPerResidual, since a
  // ceres::LossFunction acts on a whole residual block.
  virtual ceres::CostFunction* CreateCeresRowCostFunction(int row) const {
    (void)row;
    return nullptr;
  }
};

// What a residual block's robust loss acts on (see the top of this file).
enum class LossScope {
  kBlock,        // rho(|r|^2) of the whole block
  kPerResidual,  // sum over rows of rho(r_m^2)
};

// Adapter: a ceres::CostFunction on blocks WITHOUT manifolds as a term
// (tangent = ambient). Owns the cost function.
class CeresCostTerm final : public ResidualTerm {
 public:
  // `clone` re-creates an equal cost function for the Ceres backend.
  CeresCostTerm(std::unique_ptr<ceres::CostFunction> cost,
                std::function<ceres::CostFunction*()> clone)
      : cost_(std::move(cost)), clone_(std::move(clone)) {}
  int NumResiduals() const override { return cost_->num_residuals(); }
  bool Evaluate(const double* const* parameters, double* residuals,
                double* const* jacobians) const override {
    return cost_->Evaluate(parameters, residuals,
                           const_cast<double**>(jacobians));
  }
  ceres::CostFunction* CreateCeresCostFunction() const override {
    return clone_ ? clone_() : nullptr;
  }

 private:
  std::unique_ptr<ceres::CostFunction> cost_;
  std::function<ceres::CostFunction*()> clone_;
};

class NllsProblem {
 public:
  struct ParameterBlock {
    double* values = nullptr;  // not owned
    int size = 0;
    int tangent_size = 0;
    std::shared_ptr<const Manifold> manifold;  // null: Euclidean
    bool constant = false;
  };
  struct ResidualBlock {
    std::unique_ptr<ResidualTerm> term;
    std::vector<int> blocks;  // parameter block ids
    double weight = 1.0;      // term weight, >= 0
    RobustLoss loss;
    LossScope loss_scope = LossScope::kBlock;
  };

  NllsProblem() = default;
  NllsProblem(const NllsProblem&) = delete;
  NllsProblem& operator=(const NllsProblem&) = delete;
  NllsProblem(NllsProblem&&) = default;
  NllsProblem& operator=(NllsProblem&&) = default;

  // Returns the block id. `values` must outlive the problem's solves.
  int AddParameterBlock(double* values, int size,
                        std::shared_ptr<const Manifold> manifold = nullptr);
  void SetParameterBlockConstant(int block, bool constant = true);
  // CHECK-fails on unknown block ids or a negative weight.
  int AddResidualBlock(std::unique_ptr<ResidualTerm> term,
                       std::vector<int> blocks, double weight = 1.0,
                       const RobustLoss& loss = {},
                       LossScope loss_scope = LossScope::kBlock);

  int NumParameterBlocks() const {
    return static_cast<int>(parameter_blocks_.size());
  }
  int NumResidualBlocks() const {
    return static_cast<int>(residual_blocks_.size());
  }
  const ParameterBlock& parameter_block(int i) const {
    return parameter_blocks_[i];
  }
  const ResidualBlock& residual_block(int i) const {
    return residual_blocks_[i];
  }
  ResidualBlock& mutable_residual_block(int i) { return residual_blocks_[i]; }
  int64_t NumResiduals() const { return num_residuals_; }

 private:
  std::vector<ParameterBlock> parameter_blocks_;
  std::vector<ResidualBlock> residual_blocks_;
  int64_t num_residuals_ = 0;
};

}  // namespace bundle

#endif  // SOLVERS_NLLS_PROBLEM_H_
