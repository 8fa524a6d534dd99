// Sparse keypoint residual (BundleFusion eq. 2): a matched 3-D keypoint pair
// of frames i and j, compared in the world frame. Three residuals, never
// merged into a norm:
//   r = world_from_cam_i * p_i - world_from_cam_j * p_j        (metres)
// with p_i, p_j the keypoint lifted to 3-D in its own camera frame. The term
// weight and robust loss are applied by the problem, not here.
#ifndef RESIDUALS_SPARSE_KEYPOINT_RESIDUAL_H_
#define RESIDUALS_SPARSE_KEYPOINT_RESIDUAL_H_

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "libbundle/geometry/pose_manifold.h"

namespace bundle {

namespace internal {

// The shared maths: world-frame difference of the two transformed points.
template <typename T>
void SparseKeypointDifference(const T* world_from_cam_i,
                              const T* world_from_cam_j,
                              const Eigen::Vector3d& point_in_cam_i,
                              const Eigen::Vector3d& point_in_cam_j,
                              T* residual) {
  const Eigen::Matrix<T, 3, 1> point_i =
      PoseRotation(world_from_cam_i) * point_in_cam_i.cast<T>() +
      PoseTranslation(world_from_cam_i);
  const Eigen::Matrix<T, 3, 1> point_j =
      PoseRotation(world_from_cam_j) * point_in_cam_j.cast<T>() +
      PoseTranslation(world_from_cam_j);
  for (int k = 0; k < 3; ++k) residual[k] = point_i[k] - point_j[k];
}

}  // namespace internal

struct SparseKeypointResidual {
  static constexpr int kNumResiduals = 3;

  SparseKeypointResidual(const Eigen::Vector3d& point_in_cam_i,
                         const Eigen::Vector3d& point_in_cam_j)
      : point_in_cam_i(point_in_cam_i), point_in_cam_j(point_in_cam_j) {}

  template <typename T>
  bool operator()(const T* world_from_cam_i, const T* world_from_cam_j,
                  T* residual) const {
    internal::SparseKeypointDifference(world_from_cam_i, world_from_cam_j,
                                       point_in_cam_i, point_in_cam_j,
                                       residual);
    return true;
  }

  // AutoDiffCostFunction<SparseKeypointResidual, 3, 7, 7>; caller owns it.
  static ceres::CostFunction* Create(const Eigen::Vector3d& point_in_cam_i,
                                     const Eigen::Vector3d& point_in_cam_j);

  const Eigen::Vector3d point_in_cam_i;
  const Eigen::Vector3d point_in_cam_j;
};

// Analytic sibling: the same residual and its Jacobians with respect to the
// 6-dof left tangent of each pose (pose_manifold.h), row-major 3x6. Jacobian
// pointers may be null. Always returns true.
//   d r / d(dtheta_i, dt_i) = [ -[R_i p_i]x ,  I ]
//   d r / d(dtheta_j, dt_j) = [  [R_j p_j]x , -I ]
struct SparseKeypointResidualAnalytic {
  static constexpr int kNumResiduals = 3;

  SparseKeypointResidualAnalytic(const Eigen::Vector3d& point_in_cam_i,
                                 const Eigen::Vector3d& point_in_cam_j)
      : point_in_cam_i(point_in_cam_i), point_in_cam_j(point_in_cam_j) {}

  bool Evaluate(const double* world_from_cam_i, const double* world_from_cam_j,
                double* residual, double* jacobian_i, double* jacobian_j) const;

  const Eigen::Vector3d point_in_cam_i;
  const Eigen::Vector3d point_in_cam_j;
};

}  // namespace bundle

#endif  // RESIDUALS_SPARSE_KEYPOINT_RESIDUAL_H_
