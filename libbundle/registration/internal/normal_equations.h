// The 6x6 Gauss-Newton system of the linearised ICP metrics (point-to-plane,
// symmetric, with the colour term), with the increment x = (omega, t) of the
// left update T <- Exp(x) * T: summed per pair, mirrored, moved to the
// pairs' centre for the symmetric metric, and solved over the constrained
// eigen-directions only.
#ifndef LIBBUNDLE_REGISTRATION_INTERNAL_NORMAL_EQUATIONS_H_
#define LIBBUNDLE_REGISTRATION_INTERNAL_NORMAL_EQUATIONS_H_

#include <cstdint>
#include <vector>

#include "libbundle/geometry/eigen_types.h"
#include "libbundle/registration/association.h"

namespace bundle {
namespace internal {

// The normal equations of one iteration (H upper triangle while summing).
struct NormalEquations {
  Matrix6d H = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero();
  double cost = 0;          // sum of squared weighted residuals
  double geometric_sq = 0;  // sum of squared point-to-plane residuals
  Vector3d center_sum = Vector3d::Zero();  // sum of (p + q) / 2
  int64_t count = 0;

  // H += J J^T (upper triangle), b += J r.
  void Add(const Vector6d& J, double r) {
    for (int i = 0; i < 6; ++i) {
      const double Ji = J[i];
      for (int j = i; j < 6; ++j) H(i, j) += Ji * J[j];
      b[i] += Ji * r;
    }
    cost += r * r;
  }
  NormalEquations& operator+=(const NormalEquations& o) {
    H += o.H;
    b += o.b;
    cost += o.cost;
    geometric_sq += o.geometric_sq;
    center_sum += o.center_sum;
    count += o.count;
    return *this;
  }
};

// Adds the rows of one pair: the point-to-plane (symmetric = false) or the
// symmetric residual and the colour residual. Symmetric rows are linearised
// about the origin; CenterSymmetric moves them to the pairs' centroid.
// Always inlined: it is the body of the fused association loop, and GCC 12
// left it out of line there once it had external linkage (4% slower ICP,
// icp_benchmark).
[[gnu::always_inline]] inline void AddPairRows(const IcpPair& pair,
                                               bool symmetric,
                                               double color_weight,
                                               NormalEquations* eq) {
  Vector6d J;
  double r;
  const double plane = (pair.p - pair.q).dot(pair.n_q);
  if (symmetric) {
    const Vector3d n = pair.n_p + pair.n_q;
    r = (pair.p - pair.q).dot(n);
    J.head<3>() = (pair.p + pair.q).cross(n);
    J.tail<3>() = n;
    eq->center_sum += 0.5 * (pair.p + pair.q);
  } else {
    r = plane;
    J.head<3>() = pair.p.cross(pair.n_q);
    J.tail<3>() = pair.n_q;
  }
  eq->Add(J, r);
  eq->geometric_sq += plane * plane;
  ++eq->count;
  if (pair.has_color && color_weight > 0) {
    const Vector3d& g = pair.color_gradient;
    Vector6d Jc;
    // Symmetric: M x ~ x + 2 a x (x - c) + t to first order.
    Jc.head<3>() =
        symmetric ? Vector3d(2.0 * pair.p.cross(g)) : Vector3d(pair.p.cross(g));
    Jc.tail<3>() = g;
    eq->Add(color_weight * Jc, color_weight * pair.color_residual);
  }
}

// Mirrors H's upper triangle.
void Symmetrize(NormalEquations* eq);

// The symmetric rows about the origin, J = [u; v], moved to the centre c:
// [u - 2 c x v; v] = A J with A = [I, -2 [c]x; 0, I], so H <- A H A^T and
// b <- A b. Returns c (zero without pairs).
Vector3d CenterSymmetric(NormalEquations* eq);

// Solves H x = -b over the eigen-directions whose eigenvalue exceeds `ratio`
// times the largest; the others are not updated and are counted in
// *num_degenerate. *eigenvalue_ratio: smallest / largest eigenvalue.
Vector6d SolveTruncated(const Matrix6d& H, const Vector6d& b, double ratio,
                        double* eigenvalue_ratio, int* num_degenerate);

// The normal equations of the valid stored pairs (symmetric rows about the
// origin), H mirrored. Parallel over a fixed partition (kIcpBlockSize) and
// summed in block order, so the result does not depend on num_threads.
NormalEquations SumPairRows(const std::vector<IcpPair>& pairs, bool symmetric,
                            double color_weight, int num_threads);

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_INTERNAL_NORMAL_EQUATIONS_H_
