// The pose manifold shared by every solver (DESIGN.md "Conventions").
//
// A pose parameter block is world_from_cam as 7 numbers: qx qy qz qw tx ty tz.
//
// The hand-written solvers (through PoseManifold, solvers/nlls_problem.h)
// and the analytic Jacobians in residuals/ use a LEFT update with a 6-vector
// delta = (dtheta, dt), rotation first:
//   R <- Exp(dtheta) * R,   t <- t + dt
// where dtheta is a rotation vector in the world frame (radians) and dt a
// translation in metres. Every analytic Jacobian in residuals/ is the
// derivative with respect to this delta at delta = 0.
//
// Ceres uses ProductManifold<EigenQuaternionManifold, EuclideanManifold<3>>
// (its quaternion tangent is half a rotation vector, also on the left;
// PoseManifold creates it); both parametrise the same poses, so the minima
// are the same.
#ifndef LIBBUNDLE_GEOMETRY_POSE_MANIFOLD_H_
#define LIBBUNDLE_GEOMETRY_POSE_MANIFOLD_H_

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "libbundle/geometry/pose.h"

namespace bundle {

constexpr int kPoseParameterSize = 7;
constexpr int kPoseTangentSize = 6;

// x_plus = x [+] delta (left update above). Works on jets; x_plus may not
// alias x.
template <typename T>
void PosePlus(const T* x, const T* delta, T* x_plus) {
  const Eigen::Quaternion<T> q(x[3], x[0], x[1], x[2]);
  const Eigen::Matrix<T, 3, 1> dtheta(delta[0], delta[1], delta[2]);
  const Eigen::Quaternion<T> q_plus = QuaternionExp(dtheta) * q;
  x_plus[0] = q_plus.x();
  x_plus[1] = q_plus.y();
  x_plus[2] = q_plus.z();
  x_plus[3] = q_plus.w();
  for (int k = 0; k < 3; ++k) x_plus[4 + k] = x[4 + k] + delta[3 + k];
}

namespace internal {

// Rotation part of a 7-parameter pose as a matrix and its translation.
template <typename T>
Eigen::Matrix<T, 3, 3> PoseRotation(const T* pose) {
  return Eigen::Quaternion<T>(pose[3], pose[0], pose[1], pose[2])
      .toRotationMatrix();
}
template <typename T>
Eigen::Matrix<T, 3, 1> PoseTranslation(const T* pose) {
  return Eigen::Matrix<T, 3, 1>(pose[4], pose[5], pose[6]);
}

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_GEOMETRY_POSE_MANIFOLD_H_
