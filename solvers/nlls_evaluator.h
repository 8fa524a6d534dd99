// Evaluation of an NllsProblem for the hand-written solvers: cost, gradient
// and the block-sparse normal equations in the tangent space of the
// non-constant parameter blocks, in parallel and deterministic.
//
// Determinism: residual blocks are cut into consecutive chunks of about equal
// residual counts; the cut depends only on the problem (never on the thread
// count). Each chunk accumulates into its own buffers in block order (its
// gradient, and only the H blocks its terms touch), and the chunk buffers are
// summed in chunk order. 1 and N threads give identical bits.
//
// Terms with a factored Jacobian (ResidualTerm::FactorRank, the dense pairs)
// accumulate U^T W U once per term and map it through the factors, which
// is the same sum in another order (equal to rounding).
//
// Robust losses by IRLS: a block with squared norm s contributes
//   cost     0.5 w rho(s)
//   gradient w rho'(s) J^T r          (the exact gradient)
//   H        w rho'(s) J^T J          (the IRLS / Gauss-Newton model)
// and a block with LossScope::kPerResidual the same per row m (s_m = r_m^2,
// J_m its Jacobian row): the sums over m of 0.5 w rho(s_m),
// w rho'(s_m) J_m^T r_m and w rho'(s_m) J_m^T J_m.
//
// Memory: besides the problem, O(parameter blocks + H blocks + residual
// blocks) plus, for the matrix-free product only, the weighted Jacobian (one
// value per residual row and tangent dimension).
#ifndef SOLVERS_NLLS_EVALUATOR_H_
#define SOLVERS_NLLS_EVALUATOR_H_

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "solvers/block_sparse_matrix.h"
#include "solvers/nlls_problem.h"

namespace bundle {

// The weighted Jacobian sqrt(w rho') J (per row for per-residual losses),
// stored per residual block, for the matrix-free J^T (J x) product.
struct WeightedJacobian {
  std::vector<double> values;  // per block, per variable block, row-major
};

class NllsEvaluator {
 public:
  // `loss_override`: when set, replaces every residual block's loss.
  NllsEvaluator(const NllsProblem* problem, int num_threads,
                std::optional<RobustLoss> loss_override = std::nullopt);

  // Tangent dimension of the non-constant blocks.
  int NumEffectiveParameters() const { return num_effective_parameters_; }
  int NumVariableBlocks() const {
    return static_cast<int>(variable_block_.size());
  }
  // An empty matrix with the structure of the normal equations.
  BlockSparseSymmetricMatrix CreateHessian() const;

  // Cost at the current parameter values; false when a term fails or the
  // cost is not finite.
  bool Cost(double* cost) const;
  // Cost, gradient (size NumEffectiveParameters) and, when non-null, H
  // (CreateHessian() structure; only diagonal blocks when diagonal_only) and
  // the weighted Jacobian for matrix-free products.
  bool Linearize(double* cost, Eigen::VectorXd* gradient,
                 BlockSparseSymmetricMatrix* H, bool diagonal_only,
                 WeightedJacobian* jacobian) const;
  // y = J^T J x with a Jacobian from Linearize (deterministic, parallel).
  void MultiplyJtJ(const WeightedJacobian& jacobian, const double* x,
                   double* y) const;
  // Number of residual rows (the size of Residuals and of J x).
  int64_t NumResiduals() const { return num_residuals_; }
  // The weighted residuals sqrt(w_k) r_k at the current parameter values,
  // stacked in block order, robust losses ignored (the plain least-squares
  // residual vector whose Jacobian Linearize stores for a problem without
  // robust losses); false when a term fails or a value is not finite.
  bool Residuals(Eigen::VectorXd* residuals) const;
  // y = J x (size NumResiduals) and y = J^T v (size NumEffectiveParameters)
  // with a Jacobian from Linearize.
  void MultiplyJ(const WeightedJacobian& jacobian, const double* x,
                 double* y) const;
  void MultiplyJt(const WeightedJacobian& jacobian, const double* v,
                  double* y) const;

  // The values of the variable blocks, concatenated.
  std::vector<double> GetState() const;
  void SetState(const std::vector<double>& state) const;
  // Writes state [+] delta into the problem's parameter values.
  void SetStatePlus(const std::vector<double>& state,
                    const Eigen::VectorXd& delta) const;
  // |state|_2 (Euclidean norm of the ambient values).
  static double StateNorm(const std::vector<double>& state);
  // Per tangent coordinate (size NumEffectiveParameters): |x_i| of `state`
  // for a block without a manifold, whose tangent coordinates are its
  // values; +infinity on a manifold block, whose tangent coordinates have no
  // magnitude of their own.
  Eigen::VectorXd TangentMagnitudes(const std::vector<double>& state) const;

  int num_threads() const { return num_threads_; }

 private:
  struct TermLayout {
    int64_t jacobian_offset = 0;  // into WeightedJacobian::values
    int64_t residual_offset = 0;  // into the residual vector (x products)
  };
  // Evaluates the terms of chunk `chunk` into its own cost, gradient (size
  // NumEffectiveParameters; null: cost only) and H buffer (the chunk's
  // touched blocks; null: no H).
  bool EvaluateChunk(int64_t chunk, double* cost, double* gradient,
                     double* hessian, bool diagonal_only,
                     WeightedJacobian* jacobian) const;
  const RobustLoss& LossOf(int term) const;
  // Gradient/H accumulation for M residuals on 6-dof blocks, one weight for
  // the block; false (and nothing done) when a block is not 6-dof.
  template <int M>
  bool AccumulateFixed(int64_t k, int num_vars, const int* vars,
                       double* const* var_jacobians, const double* residuals,
                       double w, double* gradient, double* hessian,
                       bool diagonal_only) const;
  // Gradient/H accumulation for m rows with one weight per row
  // (LossScope::kPerResidual); `scratch` holds at least the term's Jacobian
  // size.
  void AccumulatePerRow(int64_t k, int num_vars, const int* vars,
                        double* const* var_jacobians, const double* residuals,
                        const double* row_weights, int m, double* gradient,
                        double* hessian, bool diagonal_only,
                        double* scratch) const;
  // Gradient/H accumulation of a term with a factored Jacobian
  // (ResidualTerm::FactorRank), one weight per row: B_a^T (U^T W r) and
  // B_a^T (U^T W U) B_b; `scratch` is resized to hold W U.
  void AccumulateFactored(int64_t k, int rank, const double* U,
                          double* const* factors, const double* residuals,
                          const double* row_weights, int m, double* gradient,
                          double* hessian, bool diagonal_only,
                          std::vector<double>* scratch) const;
  int64_t NumChunks() const {
    return static_cast<int64_t>(chunk_begin_.size()) - 1;
  }
  // Threads for loops over chunks of terms / over variable blocks.
  int ChunkThreads() const;
  int BlockThreads() const;

  const NllsProblem* problem_;
  int num_threads_;
  std::optional<RobustLoss> loss_override_;
  std::vector<int> variable_;        // parameter block -> variable index or -1
  std::vector<int> variable_block_;  // variable index -> parameter block
  std::vector<int> tangent_offset_;  // per variable index
  std::vector<int64_t> state_offset_;
  int num_effective_parameters_ = 0;
  int64_t state_size_ = 0;
  BlockSparseSymmetricMatrix structure_;
  // Per term: for every (a, b) pair of its variable blocks, flattened at
  // pair_offset_[term], row-major over the term's blocks: the offset of the
  // H block (min, max) in the term's chunk buffer.
  std::vector<int64_t> pair_offset_;
  std::vector<int64_t> pair_hessian_offset_;
  std::vector<TermLayout> layout_;
  int64_t jacobian_size_ = 0;
  int64_t num_residuals_ = 0;
  int64_t max_jacobian_per_term_ = 0;
  int max_residuals_per_term_ = 0;
  int max_blocks_per_term_ = 0;
  // Variable index -> (term, offset of its Jacobian block in
  // WeightedJacobian::values), in term order.
  std::vector<std::vector<std::pair<int, int64_t>>> block_terms_;
  // Chunk c holds terms [chunk_begin_[c], chunk_begin_[c + 1]).
  std::vector<int64_t> chunk_begin_;
  // Size of each chunk's H buffer (the blocks its terms touch).
  std::vector<int64_t> chunk_hessian_size_;
  // Per H block b, at [source_begin_[b], source_begin_[b + 1]): the chunks
  // touching it, in chunk order, with the block's offset in their buffer.
  std::vector<int64_t> source_begin_;
  std::vector<std::pair<int, int64_t>> sources_;
  // Scratch reused between calls (an evaluator serves one solve at a time).
  mutable std::vector<std::vector<double>> chunk_gradient_;
  mutable std::vector<std::vector<double>> chunk_hessian_;
  mutable std::vector<double> products_;
};

}  // namespace bundle

#endif  // SOLVERS_NLLS_EVALUATOR_H_
