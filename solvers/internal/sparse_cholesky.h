// Linear solvers of the normal equations (H + diag(d)) x = b that factorise:
// SuiteSparse CHOLMOD sparse Cholesky (the exact reference answer) and dense
// LDLT (small problems: NIST, tests).
#ifndef SOLVERS_INTERNAL_SPARSE_CHOLESKY_H_
#define SOLVERS_INTERNAL_SPARSE_CHOLESKY_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solvers/block_sparse_matrix.h"

namespace bundle {
namespace internal {

// Sparse Cholesky with CHOLMOD (supernodal/simplicial as CHOLMOD chooses,
// AMD ordering). The symbolic analysis is made on the first solve and reused
// while the block structure stays the same (one solver per problem).
class CholmodSolver {
 public:
  CholmodSolver();
  ~CholmodSolver();
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  // False with a message when H + diag(d) is not positive definite or
  // CHOLMOD fails; `diagonal` may be empty.
  bool Solve(const BlockSparseSymmetricMatrix& H,
             const Eigen::VectorXd& diagonal, const Eigen::VectorXd& b,
             Eigen::VectorXd* x, std::string* message);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Dense LDLT of H + diag(d). False when it is not positive definite.
bool SolveDenseLdlt(const BlockSparseSymmetricMatrix& H,
                    const Eigen::VectorXd& diagonal, const Eigen::VectorXd& b,
                    Eigen::VectorXd* x, std::string* message);

}  // namespace internal
}  // namespace bundle

#endif  // SOLVERS_INTERNAL_SPARSE_CHOLESKY_H_
