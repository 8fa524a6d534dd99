// The pair path shared by the dense residual families (point_to_plane_
// residual.h, photometric_residual.h): all selected pixels of frame j
// against frame i evaluated in one loop, each pose's rotation computed once
// per pair instead of several times per pixel, with the per-pixel maths of
// the families' functors (same residuals, same association), and the
// Jacobians in a factored form.
//
// Factored Jacobian. A dense residual depends on the poses only through the
// world point w = R_j p_j + t_j of pixel p_j, seen from camera i. With
// g = dr/dw (world frame; R_i n_i for point-to-plane) and the left tangent
// of pose_manifold.h,
//   dr/d(dtheta_j, dt_j) = [ (w - t_j) x g ;  g ]^T
//   dr/d(dtheta_i, dt_i) = [ -(w - t_i) x g ; -g ]^T
// so both are one world-frame 6-vector per row, u = [w x g ; g], times a
// 6x6 factor of the pair:
//   J_j = u^T B_j,   B_j =  [[I, 0], [[t_j]x, I]]
//   J_i = u^T B_i,   B_i = -[[I, 0], [[t_i]x, I]]
// (u_a^T + u_b^T [t]x = (w x g + g x t)^T = ((w - t) x g)^T). The normal
// equations of a pair are then B_a^T (U^T W U) B_b: one 6x6 rank-1 update
// per pixel instead of three (H_ii, H_ij, H_jj).
//
// Frozen association: a pair's association (per row the pixel of frame i,
// or the bilinear cell for colour; -1 = invalid) can be taken at one set of
// poses and kept, which makes the residuals smooth in the poses (the live
// association is piecewise constant, so the live cost is piecewise smooth).
// At poses where the live association equals the frozen one, the residuals
// are the same.
#ifndef RESIDUALS_DENSE_PAIR_H_
#define RESIDUALS_DENSE_PAIR_H_

#include <cstdint>

#include <Eigen/Core>

#include "libbundle/geometry/pose_manifold.h"

namespace bundle {

// A row's association: the pixel (point-to-plane) or the top-left pixel of
// the bilinear cell (photometric) of frame i; kNoAssociation when invalid.
using DenseAssociation = int32_t;
constexpr DenseAssociation kNoAssociation = -1;

// Rank of the factored Jacobian (the size of u).
constexpr int kDensePairFactorRank = 6;

// The rotations and translations of a pair's poses, computed once.
struct DensePairPoses {
  DensePairPoses(const double* world_from_cam_i, const double* world_from_cam_j)
      : R_i(internal::PoseRotation(world_from_cam_i)),
        R_j(internal::PoseRotation(world_from_cam_j)),
        t_i(internal::PoseTranslation(world_from_cam_i)),
        t_j(internal::PoseTranslation(world_from_cam_j)) {}
  // The expression of internal::TransformIntoCamI (the same rounding):
  // point of camera j into camera i, and its world point.
  Eigen::Vector3d IntoCamI(const Eigen::Vector3d& point_in_cam_j,
                           Eigen::Vector3d* point_in_world) const {
    *point_in_world = R_j * point_in_cam_j + t_j;
    return R_i.transpose() * (*point_in_world - t_i);
  }

  const Eigen::Matrix3d R_i;
  const Eigen::Matrix3d R_j;
  const Eigen::Vector3d t_i;
  const Eigen::Vector3d t_j;
};

// Writes u = [w x g ; g] into `row` (6 values).
inline void DensePairFactorRow(const Eigen::Vector3d& point_in_world,
                               const Eigen::Vector3d& dr_dworld, double* row) {
  const Eigen::Vector3d a = point_in_world.cross(dr_dworld);
  row[0] = a[0];
  row[1] = a[1];
  row[2] = a[2];
  row[3] = dr_dworld[0];
  row[4] = dr_dworld[1];
  row[5] = dr_dworld[2];
}

// B_i and B_j above (6x6, row-major; either may be null).
inline void DensePairJacobianFactors(const double* world_from_cam_i,
                                     const double* world_from_cam_j,
                                     double* factor_i, double* factor_j) {
  using Block = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
  auto fill = [](const double* pose, double sign, double* out) {
    Eigen::Map<Block> B(out);
    B.setIdentity();
    B.block<3, 3>(3, 0) =
        Skew(Eigen::Vector3d(internal::PoseTranslation(pose)));
    B *= sign;
  };
  if (factor_i != nullptr) fill(world_from_cam_i, -1.0, factor_i);
  if (factor_j != nullptr) fill(world_from_cam_j, 1.0, factor_j);
}

}  // namespace bundle

#endif  // RESIDUALS_DENSE_PAIR_H_
