// Dense depth residual (BundleFusion eq. 3): projective point-to-plane
// between the dense caches (libbundle/geometry/dense_frame.h) of frames i and
// j. Pixel k of frame j, with camera-frame point p_j, is transformed into
// camera i,
//   q = cam_i_from_world * world_from_cam_j * p_j,
// projected with i's pinhole camera, and associated with i's nearest pixel,
// whose point p_i and normal n_i (camera i) give one residual (metres):
//   r = n_i . (q - p_i).
// Invalid (zero residual and Jacobian, return true): q behind camera i or
// projecting outside i's image, i's pixel without depth or normal, j's pixel
// without depth or normal, |q - p_i| > max_distance, or the normals of j
// (rotated into i) and i with a cosine below min_normal_dot
// (DenseResidualOptions). The association is re-made at every evaluation and
// is piecewise constant: derivatives flow through q only.
#ifndef RESIDUALS_POINT_TO_PLANE_RESIDUAL_H_
#define RESIDUALS_POINT_TO_PLANE_RESIDUAL_H_

#include <cstddef>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "libbundle/geometry/dense_frame.h"
#include "libbundle/geometry/pose_manifold.h"
#include "residuals/dense_pair.h"
#include "residuals/dense_residual_options.h"

namespace bundle {

namespace internal {

// q = cam_i_from_world * world_from_cam_j * p_j; also returns the world
// point when `point_in_world` is non-null.
template <typename T>
Eigen::Matrix<T, 3, 1> TransformIntoCamI(
    const T* world_from_cam_i, const T* world_from_cam_j,
    const Eigen::Vector3d& point_in_cam_j,
    Eigen::Matrix<T, 3, 1>* point_in_world) {
  const Eigen::Matrix<T, 3, 1> world =
      PoseRotation(world_from_cam_j) * point_in_cam_j.cast<T>() +
      PoseTranslation(world_from_cam_j);
  if (point_in_world != nullptr) *point_in_world = world;
  return PoseRotation(world_from_cam_i).transpose() *
         (world - PoseTranslation(world_from_cam_i));
}

// The shared maths. Returns false (residual untouched) when invalid; on
// success *pixel_i is the associated pixel of frame i.
template <typename T>
bool PointToPlane(const DenseFrame& frame_i,
                  const Eigen::Matrix<T, 3, 1>& point_in_cam_i,
                  const Eigen::Vector3d& normal_of_j_in_cam_i,
                  const DenseResidualOptions& options, T* residual,
                  std::size_t* pixel_i) {
  T pixel[2];
  if (!frame_i.camera.Project(point_in_cam_i.data(), pixel)) return false;
  std::size_t index = 0;
  if (!frame_i.NearestPixel(pixel[0], pixel[1], &index)) return false;
  if (!frame_i.HasValidPoint(index)) return false;
  const Eigen::Vector3d target = frame_i.PointInCam(index);
  const Eigen::Vector3d normal = frame_i.NormalInCam(index);
  const Eigen::Vector3d q(ScalarValue(point_in_cam_i[0]),
                          ScalarValue(point_in_cam_i[1]),
                          ScalarValue(point_in_cam_i[2]));
  if (!((q - target).norm() <= options.max_distance)) return false;
  if (!(normal.dot(normal_of_j_in_cam_i) >= options.min_normal_dot)) {
    return false;
  }
  *residual = normal.cast<T>().dot(point_in_cam_i - target.cast<T>());
  *pixel_i = index;
  return true;
}

}  // namespace internal

struct PointToPlaneResidual {
  static constexpr int kNumResiduals = 1;

  // Frames are not owned and must outlive the functor. pixel_j must have
  // valid depth in frame_j (else every evaluation is invalid).
  PointToPlaneResidual(const DenseFrame* frame_i, const DenseFrame* frame_j,
                       std::size_t pixel_j,
                       const DenseResidualOptions& options = {});

  template <typename T>
  bool operator()(const T* world_from_cam_i, const T* world_from_cam_j,
                  T* residual) const {
    residual[0] = T(0.0);
    if (!valid_j) return true;
    const Eigen::Matrix<T, 3, 1> q = internal::TransformIntoCamI(
        world_from_cam_i, world_from_cam_j, point_in_cam_j,
        static_cast<Eigen::Matrix<T, 3, 1>*>(nullptr));
    const Eigen::Vector3d normal_in_i =
        NormalOfJInCamI(world_from_cam_i, world_from_cam_j);
    std::size_t pixel_i = 0;
    internal::PointToPlane(*frame_i, q, normal_in_i, options, residual,
                           &pixel_i);
    return true;
  }

  // AutoDiffCostFunction<PointToPlaneResidual, 1, 7, 7>; caller owns it.
  static ceres::CostFunction* Create(const DenseFrame* frame_i,
                                     const DenseFrame* frame_j,
                                     std::size_t pixel_j,
                                     const DenseResidualOptions& options = {});

  // R_i^T R_j n_j from the scalar parts of the poses (used for gating only).
  template <typename T>
  Eigen::Vector3d NormalOfJInCamI(const T* world_from_cam_i,
                                  const T* world_from_cam_j) const {
    double pose_i[7];
    double pose_j[7];
    for (int k = 0; k < 7; ++k) {
      pose_i[k] = internal::ScalarValue(world_from_cam_i[k]);
      pose_j[k] = internal::ScalarValue(world_from_cam_j[k]);
    }
    return internal::PoseRotation(pose_i).transpose() *
           (internal::PoseRotation(pose_j) * normal_in_cam_j);
  }

  const DenseFrame* frame_i;
  const DenseFrame* frame_j;
  const std::size_t pixel_j;
  const DenseResidualOptions options;
  bool valid_j = false;
  Eigen::Vector3d point_in_cam_j = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_in_cam_j = Eigen::Vector3d::Zero();
};

// Analytic sibling: same residual, Jacobians (1x6 each, nullable) with
// respect to the left tangent of each pose (pose_manifold.h). With
// w = R_j p_j + t_j and q = R_i^T (w - t_i):
//   dq/d(dtheta_j, dt_j) = [ -R_i^T [R_j p_j]x ,  R_i^T ]
//   dq/d(dtheta_i, dt_i) = [  R_i^T [w - t_i]x , -R_i^T ]
//   dr/d. = n_i^T dq/d.
// Returns true; invalid pixels give zeros.
struct PointToPlaneResidualAnalytic {
  static constexpr int kNumResiduals = 1;

  PointToPlaneResidualAnalytic(const DenseFrame* frame_i,
                               const DenseFrame* frame_j, std::size_t pixel_j,
                               const DenseResidualOptions& options = {})
      : functor(frame_i, frame_j, pixel_j, options) {}

  bool Evaluate(const double* world_from_cam_i, const double* world_from_cam_j,
                double* residual, double* jacobian_i, double* jacobian_j) const;

  const PointToPlaneResidual functor;
};

// Pair path (dense_pair.h): the residuals of pixels `pixels_j` of frame j
// against frame i in one loop, per pixel the maths (and the association) of
// PointToPlaneResidual, and the factor rows u = [w x g ; g], g = R_i n_i.
// Frames are not owned and must outlive this object.
class PointToPlanePairAnalytic {
 public:
  PointToPlanePairAnalytic(const DenseFrame* frame_i, const DenseFrame* frame_j,
                           const DenseResidualOptions& options = {})
      : frame_i_(frame_i), frame_j_(frame_j), options_(options) {}

  // residuals[k] for pixel pixels_j[k], k < num_rows (0 where invalid).
  // frozen: null associates every row at these poses; else frozen[k] is row
  //   k's pixel of frame i (kNoAssociation: invalid) and the residual is
  //   n_i . (q - p_i) with that pixel, without re-association or gating.
  // u: when non-null, num_rows x 6 row-major factor rows (zero where
  //   invalid). association: when non-null, the association used per row.
  void Evaluate(const double* world_from_cam_i, const double* world_from_cam_j,
                const int* pixels_j, int num_rows,
                const DenseAssociation* frozen, double* residuals, double* u,
                DenseAssociation* association) const;

  // The autodiff functor of row pixel_j (PointToPlaneResidual::Create).
  ceres::CostFunction* CreateCostFunction(std::size_t pixel_j) const {
    return PointToPlaneResidual::Create(frame_i_, frame_j_, pixel_j, options_);
  }

 private:
  const DenseFrame* frame_i_;
  const DenseFrame* frame_j_;
  DenseResidualOptions options_;
};

}  // namespace bundle

#endif  // RESIDUALS_POINT_TO_PLANE_RESIDUAL_H_
