// Noise-aware sparse keypoint residual: the world-frame difference of
// SparseKeypointResidual (BundleFusion eq. 2) whitened by the inverse of its
// covariance under a Kinect-like depth noise model (Khoshelham & Elberink,
// Sensors 2012; Nguyen, Izadi & Lovell, 3DIMPVT 2012). Three residuals,
// dimensionless (standard deviations):
//   d = world_from_cam_i * p_i - world_from_cam_j * p_j              (metres)
//   r = S d,   S^T S = Sigma^-1,
//   Sigma = R_i C(p_i) R_i^T + R_j C(p_j) R_j^T
//   C(p)  = s_a(z)^2 u u^T + s_l(z)^2 (I - u u^T),   u = p / |p|, z = p_z
//   s_a(z) = max(axial_sigma_at_1m z^2, min_sigma)    along the viewing ray
//   s_l(z) = max(lateral_sigma_at_1m z, min_sigma)    across it
// S is computed once from the rotations of a linearisation point (the poses
// when the problem is built) and held fixed while solving, as g2o and
// COLMAP hold measurement covariances: the residual stays a smooth function
// of the poses and its Jacobian is S times the plain one. A far keypoint
// then pulls mostly across its ray, where its depth error does not reach.
// The term weight and robust loss are applied by the problem, not here.
#ifndef RESIDUALS_NOISE_AWARE_KEYPOINT_RESIDUAL_H_
#define RESIDUALS_NOISE_AWARE_KEYPOINT_RESIDUAL_H_

#include <string>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "libbundle/geometry/pose_manifold.h"
#include "residuals/sparse_keypoint_residual.h"

namespace bundle {

// Depth-sensor noise of a keypoint lifted to 3-D (config keys
// "<level>.sparse_noise.<field>").
struct KeypointNoiseModel {
  // Axial (along the ray) standard deviation at 1 m, metres; grows with
  // z^2 (Khoshelham & Elberink: 1.4 mm random error; disparity rounding to
  // 1/8 px adds about as much).
  double axial_sigma_at_1m = 0.0028;
  // Lateral (across the ray) standard deviation at 1 m, metres; grows with
  // z: about one pixel of keypoint localisation at 525 px focal length.
  double lateral_sigma_at_1m = 0.002;
  // Floor of both standard deviations, metres.
  double min_sigma = 0.0005;

  // Message names the key relative to the model, e.g.
  // "min_sigma = 0; must be a finite number > 0"; its owner names the whole
  // key (ValidateChild, libbundle/util/validation.h).
  bool Validate(std::string* error) const;
};

// C(p) above, in the camera frame of `point_in_cam` (metres^2).
Eigen::Matrix3d KeypointCovariance(const Eigen::Vector3d& point_in_cam,
                                   const KeypointNoiseModel& model);

// S above (upper triangular, 1/metres) for rotations R_i, R_j of
// world_from_cam_i and world_from_cam_j.
Eigen::Matrix3d KeypointSqrtInformation(const Eigen::Matrix3d& rotation_i,
                                        const Eigen::Vector3d& point_in_cam_i,
                                        const Eigen::Matrix3d& rotation_j,
                                        const Eigen::Vector3d& point_in_cam_j,
                                        const KeypointNoiseModel& model);

struct NoiseAwareKeypointResidual {
  static constexpr int kNumResiduals = 3;

  NoiseAwareKeypointResidual(const Eigen::Vector3d& point_in_cam_i,
                             const Eigen::Vector3d& point_in_cam_j,
                             const Eigen::Matrix3d& sqrt_information)
      : point_in_cam_i(point_in_cam_i),
        point_in_cam_j(point_in_cam_j),
        sqrt_information(sqrt_information) {}

  template <typename T>
  bool operator()(const T* world_from_cam_i, const T* world_from_cam_j,
                  T* residual) const {
    Eigen::Matrix<T, 3, 1> difference;
    internal::SparseKeypointDifference(world_from_cam_i, world_from_cam_j,
                                       point_in_cam_i, point_in_cam_j,
                                       difference.data());
    const Eigen::Matrix<T, 3, 1> whitened =
        sqrt_information.cast<T>() * difference;
    for (int k = 0; k < 3; ++k) residual[k] = whitened[k];
    return true;
  }

  // AutoDiffCostFunction<NoiseAwareKeypointResidual, 3, 7, 7>; caller owns
  // it.
  static ceres::CostFunction* Create(const Eigen::Vector3d& point_in_cam_i,
                                     const Eigen::Vector3d& point_in_cam_j,
                                     const Eigen::Matrix3d& sqrt_information);

  const Eigen::Vector3d point_in_cam_i;
  const Eigen::Vector3d point_in_cam_j;
  const Eigen::Matrix3d sqrt_information;
};

// Analytic sibling: S times SparseKeypointResidualAnalytic's residual and
// Jacobians (left tangent, row-major 3x6). Jacobian pointers may be null.
// Always returns true.
struct NoiseAwareKeypointResidualAnalytic {
  static constexpr int kNumResiduals = 3;

  NoiseAwareKeypointResidualAnalytic(const Eigen::Vector3d& point_in_cam_i,
                                     const Eigen::Vector3d& point_in_cam_j,
                                     const Eigen::Matrix3d& sqrt_information)
      : plain(point_in_cam_i, point_in_cam_j),
        sqrt_information(sqrt_information) {}

  bool Evaluate(const double* world_from_cam_i, const double* world_from_cam_j,
                double* residual, double* jacobian_i, double* jacobian_j) const;

  const SparseKeypointResidualAnalytic plain;
  const Eigen::Matrix3d sqrt_information;
};

}  // namespace bundle

#endif  // RESIDUALS_NOISE_AWARE_KEYPOINT_RESIDUAL_H_
