#include "libbundle/registration/internal/symmetric.h"

#include <cmath>

#include <Eigen/Geometry>

namespace bundle {
namespace internal {

Vector3d SymmetricObjective::Center(NormalEquations* eq) const {
  return CenterSymmetric(eq);
}

Pose3d SymmetricObjective::Increment(const Vector6d& x,
                                     const Vector3d& center) const {
  return SymmetricIncrement(x, center);
}

Pose3d SymmetricIncrement(const Vector6d& x, const Vector3d& center) {
  const Vector3d a_tan = x.head<3>();
  const double tan_theta = a_tan.norm();
  const double theta = std::atan(tan_theta);
  Eigen::Quaterniond half = Eigen::Quaterniond::Identity();
  if (tan_theta > 0) {
    half = Eigen::Quaterniond(Eigen::AngleAxisd(theta, a_tan / tan_theta));
  }
  const Vector3d t = x.tail<3>() * std::cos(theta);
  const Eigen::Quaterniond full = half * half;
  return Pose3d(full, half * t - (full * center) + center);
}

}  // namespace internal
}  // namespace bundle
