// symmetric: sum ((T p - q) . (n_p + n_q))^2 in Rusinkiewicz's rotate-
// halfway linearisation ("A symmetric objective function for ICP", ACM TOG
// 2019, eq. 9-10): rows J = ((p + q) x n, n), n = n_p + n_q, summed about the
// origin and moved to the pairs' centroid (CenterSymmetric); the solution
// (a tan(theta), t / cos(theta)) becomes the full transform x -> R (R (x - c)
// + t) + c. Colour rows as point_to_plane, with the halfway rotation's
// factor 2.
#ifndef LIBBUNDLE_REGISTRATION_INTERNAL_SYMMETRIC_H_
#define LIBBUNDLE_REGISTRATION_INTERNAL_SYMMETRIC_H_

#include "libbundle/registration/internal/icp_objective.h"

namespace bundle {
namespace internal {

class SymmetricObjective final : public LinearObjective {
 public:
  explicit SymmetricObjective(const IcpOptions& options)
      : LinearObjective(options, /*symmetric=*/true) {}

  // CenterSymmetric: the rows about the pairs' centroid.
  Vector3d Center(NormalEquations* eq) const override;

 protected:
  Pose3d Increment(const Vector6d& x, const Vector3d& center) const override;
};

// Rusinkiewicz 2019: the half rotation a tan(theta) and the scaled
// translation t / cos(theta) about `center` to the full transform
// x -> R (R (x - c) + t) + c.
Pose3d SymmetricIncrement(const Vector6d& x, const Vector3d& center);

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_INTERNAL_SYMMETRIC_H_
