#include "solvers/internal/pcg.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "libbundle/util/parallel_for.h"
#include "solvers/internal/parallel.h"

namespace bundle {
namespace internal {

PcgSummary SolvePcg(const LinearOperator& A,
                    const LinearOperator* preconditioner,
                    const Eigen::VectorXd& b, const PcgOptions& options,
                    PcgScratch* scratch, Eigen::VectorXd* x) {
  PcgSummary summary;
  const int64_t n = A.Size();
  if (x->size() != n) x->setZero(n);
  Eigen::VectorXd& r = scratch->r;
  Eigen::VectorXd& z = scratch->z;
  Eigen::VectorXd& p = scratch->p;
  Eigen::VectorXd& q = scratch->q;
  r.resize(n);
  z.resize(n);
  p.resize(n);
  q.resize(n);
  const double b_norm = b.norm();
  if (b_norm == 0.0) {
    x->setZero();
    summary.converged = true;
    summary.message = "zero right-hand side";
    return summary;
  }
  A.Apply(x->data(), q.data());
  r = b - q;
  double rz = 0.0;
  for (int it = 0; it < options.max_iterations; ++it) {
    summary.relative_residual = r.norm() / b_norm;
    if (summary.relative_residual <= options.relative_tolerance) {
      summary.converged = true;
      break;
    }
    if (preconditioner != nullptr) {
      preconditioner->Apply(r.data(), z.data());
    } else {
      z = r;
    }
    const double rz_new = r.dot(z);
    if (it == 0) {
      p = z;
    } else {
      p = z + (rz_new / rz) * p;
    }
    rz = rz_new;
    A.Apply(p.data(), q.data());
    const double pq = p.dot(q);
    if (!(pq > 0.0) || !std::isfinite(pq)) {
      summary.message = "PCG: p^T A p = " + std::to_string(pq) +
                        " (matrix not positive definite)";
      return summary;
    }
    const double alpha = rz / pq;
    *x += alpha * p;
    r -= alpha * q;
    summary.iterations = it + 1;
  }
  summary.relative_residual = r.norm() / b_norm;
  if (summary.relative_residual <= options.relative_tolerance) {
    summary.converged = true;
  }
  summary.message = summary.converged ? "converged" : "max iterations";
  return summary;
}

BlockJacobiPreconditioner::BlockJacobiPreconditioner(
    const BlockSparseSymmetricMatrix& H, const Eigen::VectorXd& diagonal,
    int num_threads)
    : size_(H.num_rows()), num_threads_(num_threads) {
  const int n = H.num_block_rows();
  offsets_.resize(n);
  sizes_.resize(n);
  inverses_.resize(n);
  using MatrixRM =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  ParallelFor(
      0, n, internal::ThreadsFor(n, internal::kMinParallelBlocks, num_threads),
      [&](int64_t r) {
        const int size = H.block_size(r);
        const int offset = H.block_offset(r);
        offsets_[r] = offset;
        sizes_[r] = size;
        Eigen::MatrixXd block = Eigen::Map<const MatrixRM>(
            H.BlockValues(H.DiagonalBlockIndex(r)), size, size);
        if (diagonal.size() > 0) {
          block.diagonal() += diagonal.segment(offset, size);
        }
        Eigen::LDLT<Eigen::MatrixXd> ldlt(block);
        Eigen::MatrixXd inverse;
        if (ldlt.info() == Eigen::Success && ldlt.isPositive() &&
            (ldlt.vectorD().array() > 0.0).all()) {
          inverse = ldlt.solve(Eigen::MatrixXd::Identity(size, size));
        }
        if (inverse.size() == 0 || !inverse.allFinite()) {
          inverse = Eigen::MatrixXd::Zero(size, size);
          for (int k = 0; k < size; ++k) {
            const double d = block(k, k);
            inverse(k, k) = d > 0.0 ? 1.0 / d : 1.0;
          }
        }
        inverses_[r] = std::move(inverse);
      });
}

void BlockJacobiPreconditioner::Apply(const double* x, double* y) const {
  ParallelFor(
      0, static_cast<int64_t>(inverses_.size()),
      internal::ThreadsFor(static_cast<int64_t>(inverses_.size()),
                           internal::kMinParallelBlocks, num_threads_),
      [&](int64_t r) {
        Eigen::Map<Eigen::VectorXd>(y + offsets_[r], sizes_[r]).noalias() =
            inverses_[r] *
            Eigen::Map<const Eigen::VectorXd>(x + offsets_[r], sizes_[r]);
      });
}

}  // namespace internal
}  // namespace bundle
