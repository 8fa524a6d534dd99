#include "libbundle/geometry/epipolar.h"

#include <cmath>
#include <limits>

namespace bundle {

Eigen::Matrix3d FundamentalMatrix(const CameraIntrinsics& camera,
                                  const Pose3d& cam_i_from_cam_j) {
  const Vector3d& t = cam_i_from_cam_j.translation();
  Eigen::Matrix3d t_cross;
  t_cross << 0.0, -t.z(), t.y(), t.z(), 0.0, -t.x(), -t.y(), t.x(), 0.0;
  const Eigen::Matrix3d essential =
      t_cross * cam_i_from_cam_j.rotation().toRotationMatrix();
  const Eigen::Matrix3d k_inv = camera.K().inverse();
  return k_inv.transpose() * essential * k_inv;
}

double SampsonDistance(const Eigen::Matrix3d& fundamental,
                       const Vector2d& pixel_i, const Vector2d& pixel_j) {
  const Vector3d x_i = pixel_i.homogeneous();
  const Vector3d x_j = pixel_j.homogeneous();
  const Vector3d line_i = fundamental * x_j;              // in image i
  const Vector3d line_j = fundamental.transpose() * x_i;  // in image j
  const double gradient =
      line_i.head<2>().squaredNorm() + line_j.head<2>().squaredNorm();
  if (!(gradient > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return std::abs(x_i.dot(line_i)) / std::sqrt(gradient);
}

}  // namespace bundle
