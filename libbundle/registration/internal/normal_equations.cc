#include "libbundle/registration/internal/normal_equations.h"

#include <algorithm>

#include <Eigen/Eigenvalues>

#include "libbundle/geometry/pose.h"
#include "libbundle/registration/internal/icp_common.h"
#include "libbundle/util/parallel_for.h"

namespace bundle {
namespace internal {

void Symmetrize(NormalEquations* eq) {
  eq->H.triangularView<Eigen::StrictlyLower>() =
      eq->H.transpose().triangularView<Eigen::StrictlyLower>();
}

Vector3d CenterSymmetric(NormalEquations* eq) {
  if (eq->count == 0) return Vector3d::Zero();
  const Vector3d center = eq->center_sum / static_cast<double>(eq->count);
  Matrix6d A = Matrix6d::Identity();
  A.block<3, 3>(0, 3) = -2.0 * Skew(center);
  eq->H = A * eq->H * A.transpose();
  eq->b = A * eq->b;
  return center;
}

Vector6d SolveTruncated(const Matrix6d& H, const Vector6d& b, double ratio,
                        double* eigenvalue_ratio, int* num_degenerate) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> solver(H);
  const Vector6d& values = solver.eigenvalues();
  const double largest = values(5);
  *eigenvalue_ratio = largest > 0 ? std::max(0.0, values(0)) / largest : 0;
  *num_degenerate = 0;
  Vector6d x = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {
    if (!(largest > 0) || values(k) <= ratio * largest) {
      ++*num_degenerate;
      continue;
    }
    const Vector6d v = solver.eigenvectors().col(k);
    x -= (v.dot(b) / values(k)) * v;
  }
  return x;
}

NormalEquations SumPairRows(const std::vector<IcpPair>& pairs, bool symmetric,
                            double color_weight, int num_threads) {
  NormalEquations eq = ParallelReduce(
      0, static_cast<int64_t>(pairs.size()), kIcpBlockSize, num_threads,
      NormalEquations(),
      [&](int64_t begin, int64_t end) {
        NormalEquations part;
        for (int64_t i = begin; i < end; ++i) {
          if (pairs[i].valid) {
            AddPairRows(pairs[i], symmetric, color_weight, &part);
          }
        }
        return part;
      },
      [](NormalEquations a, const NormalEquations& b) {
        a += b;
        return a;
      });
  Symmetrize(&eq);
  return eq;
}

}  // namespace internal
}  // namespace bundle
