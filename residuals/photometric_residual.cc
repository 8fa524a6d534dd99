#include "residuals/photometric_residual.h"

#include <algorithm>
#include <cmath>

#include <ceres/autodiff_cost_function.h>

namespace bundle {

PhotometricResidual::PhotometricResidual(const DenseFrame* frame_i,
                                         const DenseFrame* frame_j,
                                         std::size_t pixel_j,
                                         const DenseResidualOptions& options,
                                         double gain)
    : frame_i(frame_i), frame_j(frame_j), pixel_j(pixel_j), options(options) {
  if (internal::OnSmoothSurface(*frame_j, pixel_j) &&
      !frame_j->gradient_u.empty() && !frame_i->gradient_u.empty()) {
    reference = gain * internal::PhotometricValue(*frame_j, pixel_j,
                                                  options.photometric_signal);
    valid_j = std::isfinite(reference);
    point_in_cam_j = frame_j->PointInCam(pixel_j);
  }
}

ceres::CostFunction* PhotometricResidual::Create(
    const DenseFrame* frame_i, const DenseFrame* frame_j, std::size_t pixel_j,
    const DenseResidualOptions& options, double gain) {
  return new ceres::AutoDiffCostFunction<PhotometricResidual, 1, 7, 7>(
      new PhotometricResidual(frame_i, frame_j, pixel_j, options, gain));
}

bool PhotometricResidualAnalytic::Evaluate(const double* world_from_cam_i,
                                           const double* world_from_cam_j,
                                           double* residual, double* jacobian_i,
                                           double* jacobian_j) const {
  residual[0] = 0.0;
  using Row6 = Eigen::Matrix<double, 1, 6>;
  if (jacobian_i != nullptr) Eigen::Map<Row6>(jacobian_i).setZero();
  if (jacobian_j != nullptr) Eigen::Map<Row6>(jacobian_j).setZero();
  if (!functor.valid_j) return true;
  Eigen::Vector3d world;
  const Eigen::Vector3d q = internal::TransformIntoCamI(
      world_from_cam_i, world_from_cam_j, functor.point_in_cam_j, &world);
  double dg_du = 0.0;
  double dg_dv = 0.0;
  if (!internal::Photometric(*functor.frame_i, q, functor.reference,
                             functor.options, residual, &dg_du, &dg_dv)) {
    return true;
  }
  const CameraIntrinsics& camera = functor.frame_i->camera;
  const double inv_z = 1.0 / q.z();
  Eigen::Matrix<double, 2, 3> dpi_dq;
  dpi_dq << camera.fx * inv_z, 0.0, -camera.fx * q.x() * inv_z * inv_z, 0.0,
      camera.fy * inv_z, -camera.fy * q.y() * inv_z * inv_z;
  const Eigen::Matrix3d R_i = internal::PoseRotation(world_from_cam_i);
  const Eigen::Matrix3d R_j = internal::PoseRotation(world_from_cam_j);
  const Eigen::RowVector3d g_t =
      Eigen::RowVector2d(dg_du, dg_dv) * dpi_dq * R_i.transpose();
  if (jacobian_i != nullptr) {
    Eigen::Map<Row6> J(jacobian_i);
    J.head<3>() = g_t * Skew(Eigen::Vector3d(world - internal::PoseTranslation(
                                                         world_from_cam_i)));
    J.tail<3>() = -g_t;
  }
  if (jacobian_j != nullptr) {
    Eigen::Map<Row6> J(jacobian_j);
    J.head<3>() = -g_t * Skew(Eigen::Vector3d(R_j * functor.point_in_cam_j));
    J.tail<3>() = g_t;
  }
  return true;
}

void PhotometricPairAnalytic::Evaluate(const double* world_from_cam_i,
                                       const double* world_from_cam_j,
                                       const int* pixels_j, int num_rows,
                                       const DenseAssociation* frozen,
                                       double* residuals, double* u,
                                       DenseAssociation* association) const {
  const DenseFrame& frame_i = *frame_i_;
  const DenseFrame& frame_j = *frame_j_;
  for (int k = 0; k < num_rows; ++k) residuals[k] = 0.0;
  if (u != nullptr) {
    std::fill(u, u + static_cast<std::size_t>(kDensePairFactorRank) * num_rows,
              0.0);
  }
  if (association != nullptr) {
    std::fill(association, association + num_rows, kNoAssociation);
  }
  if (frame_j.gradient_u.empty() || frame_i.gradient_u.empty()) return;
  const DensePairPoses poses(world_from_cam_i, world_from_cam_j);
  const CameraIntrinsics& camera = frame_i.camera;
  const int width = frame_i.width;
  const PhotometricSignal signal = options_.photometric_signal;
  for (int k = 0; k < num_rows; ++k) {
    const std::size_t pixel_j = static_cast<std::size_t>(pixels_j[k]);
    if (!internal::OnSmoothSurface(frame_j, pixel_j)) continue;
    const double reference =
        gain_ * internal::PhotometricValue(frame_j, pixel_j, signal);
    if (!std::isfinite(reference)) continue;
    Eigen::Vector3d world;
    const Eigen::Vector3d q =
        poses.IntoCamI(frame_j.PointInCam(pixel_j), &world);
    double r = 0.0;
    double dg_du = 0.0;
    double dg_dv = 0.0;
    std::size_t cell = 0;
    if (frozen != nullptr) {
      if (frozen[k] == kNoAssociation) continue;
      double pixel[2];
      if (!camera.Project(q.data(), pixel)) continue;
      cell = static_cast<std::size_t>(frozen[k]);
      const int iu = static_cast<int>(cell % width);
      const int iv = static_cast<int>(cell / width);
      const double g00 = internal::PhotometricValue(frame_i, cell, signal);
      const double g10 = internal::PhotometricValue(frame_i, cell + 1, signal);
      const double g01 =
          internal::PhotometricValue(frame_i, cell + width, signal);
      const double g11 =
          internal::PhotometricValue(frame_i, cell + width + 1, signal);
      const double a = pixel[0] - iu;
      const double b = pixel[1] - iv;
      r = (1.0 - b) * ((1.0 - a) * g00 + a * g10) +
          b * ((1.0 - a) * g01 + a * g11) - reference;
      dg_du = (1.0 - b) * (g10 - g00) + b * (g11 - g01);
      dg_dv = (1.0 - a) * (g01 - g00) + a * (g11 - g10);
    } else if (!internal::Photometric(frame_i, q, reference, options_, &r,
                                      &dg_du, &dg_dv, &cell)) {
      continue;
    }
    residuals[k] = r;
    if (association != nullptr) {
      association[k] = static_cast<DenseAssociation>(cell);
    }
    if (u != nullptr) {
      const double inv_z = 1.0 / q.z();
      Eigen::Matrix<double, 2, 3> dpi_dq;
      dpi_dq << camera.fx * inv_z, 0.0, -camera.fx * q.x() * inv_z * inv_z, 0.0,
          camera.fy * inv_z, -camera.fy * q.y() * inv_z * inv_z;
      const Eigen::Vector3d dr_dworld =
          poses.R_i * (dpi_dq.transpose() * Eigen::Vector2d(dg_du, dg_dv));
      DensePairFactorRow(world, dr_dworld, u + kDensePairFactorRank * k);
    }
  }
}

double EstimatePhotometricGain(const DenseFrame& frame_i,
                               const DenseFrame& frame_j,
                               const double* world_from_cam_i,
                               const double* world_from_cam_j,
                               const int* pixels_j, int num_rows,
                               const DenseResidualOptions& options) {
  if (frame_j.gradient_u.empty() || frame_i.gradient_u.empty()) return 1.0;
  const DensePairPoses poses(world_from_cam_i, world_from_cam_j);
  double sum_i = 0.0;
  double sum_j = 0.0;
  int count = 0;
  for (int k = 0; k < num_rows; ++k) {
    const std::size_t pixel_j = static_cast<std::size_t>(pixels_j[k]);
    if (!internal::OnSmoothSurface(frame_j, pixel_j)) continue;
    const double value_j = internal::PhotometricValue(
        frame_j, pixel_j, options.photometric_signal);
    if (!std::isfinite(value_j)) continue;
    Eigen::Vector3d world;
    const Eigen::Vector3d q =
        poses.IntoCamI(frame_j.PointInCam(pixel_j), &world);
    double value_i = 0.0;
    double dg_du = 0.0;
    double dg_dv = 0.0;
    if (!internal::Photometric(frame_i, q, 0.0, options, &value_i, &dg_du,
                               &dg_dv)) {
      continue;
    }
    sum_i += value_i;
    sum_j += value_j;
    ++count;
  }
  if (count < kMinPhotometricGainRows || !(sum_j > 0.0)) return 1.0;
  const double gain = sum_i / sum_j;
  return gain >= 1.0 / kMaxPhotometricGain && gain <= kMaxPhotometricGain ? gain
                                                                          : 1.0;
}

}  // namespace bundle
