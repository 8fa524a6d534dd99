#include "residuals/point_to_plane_residual.h"

#include <ceres/autodiff_cost_function.h>

namespace bundle {

PointToPlaneResidual::PointToPlaneResidual(const DenseFrame* frame_i,
                                           const DenseFrame* frame_j,
                                           std::size_t pixel_j,
                                           const DenseResidualOptions& options)
    : frame_i(frame_i), frame_j(frame_j), pixel_j(pixel_j), options(options) {
  valid_j = frame_j->HasValidPoint(pixel_j);
  if (valid_j) {
    point_in_cam_j = frame_j->PointInCam(pixel_j);
    normal_in_cam_j = frame_j->NormalInCam(pixel_j);
  }
}

ceres::CostFunction* PointToPlaneResidual::Create(
    const DenseFrame* frame_i, const DenseFrame* frame_j, std::size_t pixel_j,
    const DenseResidualOptions& options) {
  return new ceres::AutoDiffCostFunction<PointToPlaneResidual, 1, 7, 7>(
      new PointToPlaneResidual(frame_i, frame_j, pixel_j, options));
}

bool PointToPlaneResidualAnalytic::Evaluate(const double* world_from_cam_i,
                                            const double* world_from_cam_j,
                                            double* residual,
                                            double* jacobian_i,
                                            double* jacobian_j) const {
  residual[0] = 0.0;
  using Row6 = Eigen::Matrix<double, 1, 6>;
  if (jacobian_i != nullptr) Eigen::Map<Row6>(jacobian_i).setZero();
  if (jacobian_j != nullptr) Eigen::Map<Row6>(jacobian_j).setZero();
  if (!functor.valid_j) return true;
  Eigen::Vector3d world;
  const Eigen::Vector3d q = internal::TransformIntoCamI(
      world_from_cam_i, world_from_cam_j, functor.point_in_cam_j, &world);
  std::size_t pixel_i = 0;
  if (!internal::PointToPlane(
          *functor.frame_i, q,
          functor.NormalOfJInCamI(world_from_cam_i, world_from_cam_j),
          functor.options, residual, &pixel_i)) {
    return true;
  }
  const Eigen::Matrix3d R_i = internal::PoseRotation(world_from_cam_i);
  const Eigen::Matrix3d R_j = internal::PoseRotation(world_from_cam_j);
  // n^T R_i^T, the row that every block starts with.
  const Eigen::RowVector3d n_t =
      functor.frame_i->NormalInCam(pixel_i).transpose() * R_i.transpose();
  if (jacobian_i != nullptr) {
    Eigen::Map<Row6> J(jacobian_i);
    J.head<3>() = n_t * Skew(Eigen::Vector3d(world - internal::PoseTranslation(
                                                         world_from_cam_i)));
    J.tail<3>() = -n_t;
  }
  if (jacobian_j != nullptr) {
    Eigen::Map<Row6> J(jacobian_j);
    J.head<3>() = -n_t * Skew(Eigen::Vector3d(R_j * functor.point_in_cam_j));
    J.tail<3>() = n_t;
  }
  return true;
}

void PointToPlanePairAnalytic::Evaluate(const double* world_from_cam_i,
                                        const double* world_from_cam_j,
                                        const int* pixels_j, int num_rows,
                                        const DenseAssociation* frozen,
                                        double* residuals, double* u,
                                        DenseAssociation* association) const {
  const DensePairPoses poses(world_from_cam_i, world_from_cam_j);
  const DenseFrame& frame_i = *frame_i_;
  const DenseFrame& frame_j = *frame_j_;
  for (int k = 0; k < num_rows; ++k) {
    residuals[k] = 0.0;
    double* row = u != nullptr ? u + kDensePairFactorRank * k : nullptr;
    if (row != nullptr) {
      for (int e = 0; e < kDensePairFactorRank; ++e) row[e] = 0.0;
    }
    if (association != nullptr) association[k] = kNoAssociation;
    const std::size_t pixel_j = static_cast<std::size_t>(pixels_j[k]);
    if (!frame_j.HasValidPoint(pixel_j)) continue;
    Eigen::Vector3d world;
    const Eigen::Vector3d q =
        poses.IntoCamI(frame_j.PointInCam(pixel_j), &world);
    std::size_t pixel_i = 0;
    double r = 0.0;
    if (frozen != nullptr) {
      if (frozen[k] == kNoAssociation) continue;
      pixel_i = static_cast<std::size_t>(frozen[k]);
      r = frame_i.NormalInCam(pixel_i).dot(q - frame_i.PointInCam(pixel_i));
    } else {
      const Eigen::Vector3d normal_of_j_in_cam_i =
          poses.R_i.transpose() * (poses.R_j * frame_j.NormalInCam(pixel_j));
      if (!internal::PointToPlane(frame_i, q, normal_of_j_in_cam_i, options_,
                                  &r, &pixel_i)) {
        continue;
      }
    }
    residuals[k] = r;
    if (association != nullptr) {
      association[k] = static_cast<DenseAssociation>(pixel_i);
    }
    if (row != nullptr) {
      DensePairFactorRow(world, poses.R_i * frame_i.NormalInCam(pixel_i), row);
    }
  }
}

}  // namespace bundle
