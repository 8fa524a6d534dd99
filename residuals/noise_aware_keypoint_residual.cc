#include "residuals/noise_aware_keypoint_residual.h"

#include <algorithm>
#include <cmath>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Cholesky>

#include "libbundle/util/string_util.h"
#include "libbundle/util/validation.h"

namespace bundle {

bool KeypointNoiseModel::Validate(std::string* error) const {
  const std::pair<const char*, double> fields[] = {
      {"axial_sigma_at_1m", axial_sigma_at_1m},
      {"lateral_sigma_at_1m", lateral_sigma_at_1m},
      {"min_sigma", min_sigma}};
  for (const auto& [name, value] : fields) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      return Fail(error, std::string(name) + " = " + FormatDouble(value, 6) +
                             "; must be a finite number > 0");
    }
  }
  return true;
}

Eigen::Matrix3d KeypointCovariance(const Eigen::Vector3d& point_in_cam,
                                   const KeypointNoiseModel& model) {
  const double z = std::abs(point_in_cam.z());
  const double axial =
      std::max(model.axial_sigma_at_1m * z * z, model.min_sigma);
  const double lateral =
      std::max(model.lateral_sigma_at_1m * z, model.min_sigma);
  const double norm = point_in_cam.norm();
  const Eigen::Vector3d ray = norm > 0.0 ? Eigen::Vector3d(point_in_cam / norm)
                                         : Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d along = ray * ray.transpose();
  return axial * axial * along +
         lateral * lateral * (Eigen::Matrix3d::Identity() - along);
}

Eigen::Matrix3d KeypointSqrtInformation(const Eigen::Matrix3d& rotation_i,
                                        const Eigen::Vector3d& point_in_cam_i,
                                        const Eigen::Matrix3d& rotation_j,
                                        const Eigen::Vector3d& point_in_cam_j,
                                        const KeypointNoiseModel& model) {
  const Eigen::Matrix3d covariance =
      rotation_i * KeypointCovariance(point_in_cam_i, model) *
          rotation_i.transpose() +
      rotation_j * KeypointCovariance(point_in_cam_j, model) *
          rotation_j.transpose();
  // Sigma^-1 = L L^T  =>  |L^T d|^2 = d^T Sigma^-1 d.
  const Eigen::Matrix3d information = covariance.inverse();
  const Eigen::LLT<Eigen::Matrix3d> llt(
      0.5 * (information + information.transpose()));
  return llt.matrixL().transpose();
}

ceres::CostFunction* NoiseAwareKeypointResidual::Create(
    const Eigen::Vector3d& point_in_cam_i,
    const Eigen::Vector3d& point_in_cam_j,
    const Eigen::Matrix3d& sqrt_information) {
  return new ceres::AutoDiffCostFunction<NoiseAwareKeypointResidual, 3, 7, 7>(
      new NoiseAwareKeypointResidual(point_in_cam_i, point_in_cam_j,
                                     sqrt_information));
}

bool NoiseAwareKeypointResidualAnalytic::Evaluate(
    const double* world_from_cam_i, const double* world_from_cam_j,
    double* residual, double* jacobian_i, double* jacobian_j) const {
  using RowMajor36 = Eigen::Matrix<double, 3, 6, Eigen::RowMajor>;
  Eigen::Vector3d difference;
  RowMajor36 plain_i;
  RowMajor36 plain_j;
  plain.Evaluate(world_from_cam_i, world_from_cam_j, difference.data(),
                 jacobian_i != nullptr ? plain_i.data() : nullptr,
                 jacobian_j != nullptr ? plain_j.data() : nullptr);
  Eigen::Map<Eigen::Vector3d> r(residual);
  r = sqrt_information * difference;
  if (jacobian_i != nullptr) {
    Eigen::Map<RowMajor36> J(jacobian_i);
    J = sqrt_information * plain_i;
  }
  if (jacobian_j != nullptr) {
    Eigen::Map<RowMajor36> J(jacobian_j);
    J = sqrt_information * plain_j;
  }
  return true;
}

}  // namespace bundle
