// point_to_plane: sum (n_q . (T p - q))^2 linearised with small angles
// (Chen & Medioni, "Object modelling by registration of multiple range
// images", 1992; KinectFusion, Newcombe et al. 2011, eq. 16-17): one 6x6
// Gauss-Newton step per association, rows J = (p x n_q, n_q), r = n_q .
// (p - q), plus the colour rows when IcpOptions::color_weight > 0.
#ifndef LIBBUNDLE_REGISTRATION_INTERNAL_POINT_TO_PLANE_H_
#define LIBBUNDLE_REGISTRATION_INTERNAL_POINT_TO_PLANE_H_

#include "libbundle/registration/internal/icp_objective.h"

namespace bundle {
namespace internal {

class PointToPlaneObjective final : public LinearObjective {
 public:
  explicit PointToPlaneObjective(const IcpOptions& options)
      : LinearObjective(options, /*symmetric=*/false) {}

  // Linearised about the origin: the rows stay as summed.
  Vector3d Center(NormalEquations* eq) const override {
    return Vector3d::Zero();
  }

 protected:
  // T = (QuaternionExp(omega), t).
  Pose3d Increment(const Vector6d& x, const Vector3d& center) const override;
};

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_INTERNAL_POINT_TO_PLANE_H_
