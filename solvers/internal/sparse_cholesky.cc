#include "solvers/internal/sparse_cholesky.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <cholmod.h>
#include <Eigen/Cholesky>

namespace bundle {
namespace internal {

struct CholmodSolver::Impl {
  cholmod_common common;
  cholmod_sparse* A = nullptr;
  cholmod_factor* L = nullptr;
  // For each value of A (CSC order): the source index into H.values(), and
  // the diagonal entry (row) it carries, or -1.
  std::vector<int64_t> source;
  std::vector<int> diagonal_row;
  int64_t num_rows = -1;
  int64_t num_values = -1;

  Impl() {
    cholmod_start(&common);
    // LL' (not LDL'): fails on an indefinite matrix instead of factorising it.
    common.final_ll = 1;
  }
  ~Impl() {
    if (L != nullptr) cholmod_free_factor(&L, &common);
    if (A != nullptr) cholmod_free_sparse(&A, &common);
    cholmod_finish(&common);
  }

  void BuildPattern(const BlockSparseSymmetricMatrix& H) {
    if (L != nullptr) cholmod_free_factor(&L, &common);
    if (A != nullptr) cholmod_free_sparse(&A, &common);
    // (col, row, source) of the upper triangle.
    std::vector<std::tuple<int, int, int64_t>> entries;
    for (int index = 0; index < H.num_blocks(); ++index) {
      const auto& block = H.block(index);
      const int rows = H.block_size(block.row);
      const int cols = H.block_size(block.col);
      const int ro = H.block_offset(block.row);
      const int co = H.block_offset(block.col);
      for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) {
          if (block.row == block.col && i > j) continue;
          entries.emplace_back(co + j, ro + i, block.offset + i * cols + j);
        }
      }
    }
    std::sort(entries.begin(), entries.end());
    const int n = H.num_rows();
    A = cholmod_allocate_sparse(n, n, entries.size(), /*sorted=*/1,
                                /*packed=*/1, /*stype=*/1, CHOLMOD_REAL,
                                &common);
    int* p = static_cast<int*>(A->p);
    int* rows = static_cast<int*>(A->i);
    source.resize(entries.size());
    diagonal_row.assign(entries.size(), -1);
    std::fill(p, p + n + 1, 0);
    for (size_t e = 0; e < entries.size(); ++e) {
      const auto& [col, row, src] = entries[e];
      ++p[col + 1];
      rows[e] = row;
      source[e] = src;
      if (row == col) diagonal_row[e] = row;
    }
    for (int c = 0; c < n; ++c) p[c + 1] += p[c];
    num_rows = n;
    num_values = static_cast<int64_t>(H.values().size());
  }
};

CholmodSolver::CholmodSolver() : impl_(std::make_unique<Impl>()) {}
CholmodSolver::~CholmodSolver() = default;

bool CholmodSolver::Solve(const BlockSparseSymmetricMatrix& H,
                          const Eigen::VectorXd& diagonal,
                          const Eigen::VectorXd& b, Eigen::VectorXd* x,
                          std::string* message) {
  Impl& impl = *impl_;
  if (impl.A == nullptr || impl.num_rows != H.num_rows() ||
      impl.num_values != static_cast<int64_t>(H.values().size())) {
    impl.BuildPattern(H);
  }
  double* values = static_cast<double*>(impl.A->x);
  const double* h = H.values().data();
  for (size_t e = 0; e < impl.source.size(); ++e) {
    values[e] = h[impl.source[e]];
    if (impl.diagonal_row[e] >= 0 && diagonal.size() > 0) {
      values[e] += diagonal[impl.diagonal_row[e]];
    }
  }
  if (impl.L == nullptr) {
    impl.L = cholmod_analyze(impl.A, &impl.common);
    if (impl.L == nullptr) {
      *message = "CHOLMOD analyze failed, status " +
                 std::to_string(impl.common.status);
      return false;
    }
  }
  if (!cholmod_factorize(impl.A, impl.L, &impl.common) ||
      impl.common.status == CHOLMOD_NOT_POSDEF) {
    *message = "CHOLMOD: matrix not positive definite (column " +
               std::to_string(impl.L->minor) + ")";
    return false;
  }
  cholmod_dense rhs;
  rhs.nrow = b.size();
  rhs.ncol = 1;
  rhs.nzmax = b.size();
  rhs.d = b.size();
  rhs.x = const_cast<double*>(b.data());
  rhs.z = nullptr;
  rhs.xtype = CHOLMOD_REAL;
  rhs.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* solution =
      cholmod_solve(CHOLMOD_A, impl.L, &rhs, &impl.common);
  if (solution == nullptr) {
    *message = "CHOLMOD solve failed";
    return false;
  }
  *x = Eigen::Map<const Eigen::VectorXd>(static_cast<double*>(solution->x),
                                         b.size());
  cholmod_free_dense(&solution, &impl.common);
  if (!x->allFinite()) {
    *message = "CHOLMOD: non-finite solution";
    return false;
  }
  return true;
}

bool SolveDenseLdlt(const BlockSparseSymmetricMatrix& H,
                    const Eigen::VectorXd& diagonal, const Eigen::VectorXd& b,
                    Eigen::VectorXd* x, std::string* message) {
  Eigen::MatrixXd A = H.ToDense();
  if (diagonal.size() > 0) A.diagonal() += diagonal;
  // Symmetric Jacobi equilibration S A S y = S b, x = S y with
  // S = diag(A)^(-1/2): columns of J that differ by 10^4 (NIST MGH10) make
  // cond(A) ~ 10^16 and the unscaled LDLT loses every digit of the small
  // components; scaled, cond is that of the column-normalised problem.
  Eigen::VectorXd S = Eigen::VectorXd::Ones(A.rows());
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    if (A(i, i) > 0.0 && std::isfinite(A(i, i)))
      S[i] = 1.0 / std::sqrt(A(i, i));
  }
  A = S.asDiagonal() * A * S.asDiagonal();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
    *message = "dense LDLT: matrix not positive definite";
    return false;
  }
  *x = S.asDiagonal() * ldlt.solve(S.asDiagonal() * b);
  if (!x->allFinite()) {
    *message = "dense LDLT: non-finite solution";
    return false;
  }
  return true;
}

}  // namespace internal
}  // namespace bundle
