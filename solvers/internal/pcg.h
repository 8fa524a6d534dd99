// Preconditioned conjugate gradients on a linear-operator interface, so one
// PCG serves the assembled block-sparse normal equations and the matrix-free
// J^T (J p) product (Ceres' ConjugateGradientsSolver pattern). The caller
// supplies the scratch vectors, reused across solves.
#ifndef SOLVERS_INTERNAL_PCG_H_
#define SOLVERS_INTERNAL_PCG_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solvers/block_sparse_matrix.h"

namespace bundle {
namespace internal {

// y = A x for a symmetric positive (semi-)definite A of size Size().
class LinearOperator {
 public:
  virtual ~LinearOperator() = default;
  virtual int64_t Size() const = 0;
  virtual void Apply(const double* x, double* y) const = 0;
};

struct PcgOptions {
  // Maximum PCG iterations per solve.
  int max_iterations = 100;
  // Stop when |b - A x| <= relative_tolerance * |b|.
  double relative_tolerance = 1e-6;
};

struct PcgScratch {
  Eigen::VectorXd r;
  Eigen::VectorXd z;
  Eigen::VectorXd p;
  Eigen::VectorXd q;
};

struct PcgSummary {
  int iterations = 0;
  double relative_residual = 0.0;  // |b - A x| / |b| at exit
  bool converged = false;
  std::string message;
};

// Solves A x = b starting from *x (resized and zeroed if its size differs).
// `preconditioner` applies M^-1 (null: identity).
PcgSummary SolvePcg(const LinearOperator& A,
                    const LinearOperator* preconditioner,
                    const Eigen::VectorXd& b, const PcgOptions& options,
                    PcgScratch* scratch, Eigen::VectorXd* x);

// (H + diag(diagonal)) as an operator; `diagonal` may be empty.
class BlockSparseOperator final : public LinearOperator {
 public:
  BlockSparseOperator(const BlockSparseSymmetricMatrix* H,
                      const Eigen::VectorXd* diagonal, int num_threads)
      : H_(H), diagonal_(diagonal), num_threads_(num_threads) {}
  int64_t Size() const override { return H_->num_rows(); }
  void Apply(const double* x, double* y) const override {
    H_->Multiply(x, y,
                 diagonal_ != nullptr && diagonal_->size() > 0
                     ? diagonal_->data()
                     : nullptr,
                 num_threads_);
  }

 private:
  const BlockSparseSymmetricMatrix* H_;
  const Eigen::VectorXd* diagonal_;
  int num_threads_;
};

// Block-Jacobi preconditioner: the inverses of the diagonal blocks of
// H + diag(diagonal) (LDLT; a singular block falls back to its diagonal).
class BlockJacobiPreconditioner final : public LinearOperator {
 public:
  BlockJacobiPreconditioner(const BlockSparseSymmetricMatrix& H,
                            const Eigen::VectorXd& diagonal, int num_threads);
  int64_t Size() const override { return size_; }
  void Apply(const double* x, double* y) const override;

 private:
  int64_t size_ = 0;
  int num_threads_ = 1;
  std::vector<int> offsets_;
  std::vector<int> sizes_;
  std::vector<Eigen::MatrixXd> inverses_;
};

}  // namespace internal
}  // namespace bundle

#endif  // SOLVERS_INTERNAL_PCG_H_
