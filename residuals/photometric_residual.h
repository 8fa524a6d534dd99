// Dense colour residual (BundleFusion eq. 4; the colour term of Park et al.
// 2017): pixel k of frame j, with camera-frame point p_j, is transformed into
// camera i, q = cam_i_from_world * world_from_cam_j * p_j, and projected with
// i's pinhole camera to (u, v). One residual (signal units per pixel):
//   r = S_i(u, v) - gain * S_j(k)
// with S the intensity or the intensity-gradient magnitude
// |grad I| = sqrt(gradient_u^2 + gradient_v^2)
// (DenseResidualOptions::photometric_signal), S_i sampled bilinearly
// (dense_frame.h) so r is differentiable in the poses, and gain the pair's
// exposure ratio (EstimatePhotometricGain; 1 without compensation).
// Invalid (zero residual and Jacobian, return true): j's pixel without depth,
// without a normal (a depth discontinuity: its colour mixes two surfaces
// that part in other views) or without gradient; q behind camera i; (u, v)
// outside i's image or in a cell with a pixel without gradient, depth or
// normal; or (when DenseResidualOptions::max_depth_difference > 0) i's depth
// at the nearest pixel differing from q_z by more than that (occlusion).
// Frames without normals skip the normal tests.
#ifndef RESIDUALS_PHOTOMETRIC_RESIDUAL_H_
#define RESIDUALS_PHOTOMETRIC_RESIDUAL_H_

#include <cmath>
#include <cstddef>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "libbundle/geometry/dense_frame.h"
#include "libbundle/geometry/pose_manifold.h"
#include "residuals/dense_pair.h"
#include "residuals/dense_residual_options.h"
#include "residuals/point_to_plane_residual.h"

namespace bundle {

namespace internal {

// The signal S of pixel index (NaN when a gradient is missing).
inline double PhotometricValue(const DenseFrame& frame, std::size_t index,
                               PhotometricSignal signal) {
  const double gu = frame.gradient_u[index];
  const double gv = frame.gradient_v[index];
  if (signal == PhotometricSignal::kIntensity) {
    return std::isfinite(gu + gv) ? static_cast<double>(frame.intensity[index])
                                  : gu + gv;
  }
  return std::sqrt(gu * gu + gv * gv);
}

// Pixel index is on a smooth surface: valid depth and (when the frame has
// normals) a valid normal.
inline bool OnSmoothSurface(const DenseFrame& frame, std::size_t index) {
  return frame.HasValidDepth(index) &&
         (frame.normals.empty() || frame.HasValidNormal(index));
}

// The shared maths. Samples S_i at the projection of q; returns false
// (residual untouched) when invalid. On success also returns the derivative
// of the bilinear S_i with respect to (u, v) at the scalar position, for the
// analytic Jacobian.
// `cell`, when non-null, receives the index of the cell's top-left pixel.
template <typename T>
bool Photometric(const DenseFrame& frame_i,
                 const Eigen::Matrix<T, 3, 1>& point_in_cam_i, double reference,
                 const DenseResidualOptions& options, T* residual,
                 double* dg_du, double* dg_dv, std::size_t* cell = nullptr) {
  T pixel[2];
  if (!frame_i.camera.Project(point_in_cam_i.data(), pixel)) return false;
  const double u0 = ScalarValue(pixel[0]);
  const double v0 = ScalarValue(pixel[1]);
  const int width = frame_i.width;
  const int height = frame_i.height;
  if (width < 2 || height < 2) return false;
  if (!(u0 >= 0.0 && v0 >= 0.0 && u0 <= width - 1 && v0 <= height - 1)) {
    return false;
  }
  if (options.max_depth_difference > 0.0) {
    std::size_t nearest = 0;
    if (!frame_i.NearestPixel(u0, v0, &nearest) ||
        !frame_i.HasValidDepth(nearest)) {
      return false;
    }
    const double z = ScalarValue(point_in_cam_i[2]);
    if (!(std::abs(frame_i.depth[nearest] - z) <=
          options.max_depth_difference)) {
      return false;
    }
  }
  const int iu = std::min(static_cast<int>(std::floor(u0)), width - 2);
  const int iv = std::min(static_cast<int>(std::floor(v0)), height - 2);
  const std::size_t index = frame_i.Index(iu, iv);
  const std::size_t corners[4] = {index, index + 1, index + width,
                                  index + width + 1};
  for (const std::size_t c : corners) {
    if (!OnSmoothSurface(frame_i, c)) return false;
  }
  const PhotometricSignal signal = options.photometric_signal;
  const double g00 = PhotometricValue(frame_i, corners[0], signal);
  const double g10 = PhotometricValue(frame_i, corners[1], signal);
  const double g01 = PhotometricValue(frame_i, corners[2], signal);
  const double g11 = PhotometricValue(frame_i, corners[3], signal);
  if (!std::isfinite(g00 + g10 + g01 + g11)) return false;
  const T fu = pixel[0] - T(iu);
  const T fv = pixel[1] - T(iv);
  const T one(1.0);
  residual[0] = (one - fv) * ((one - fu) * T(g00) + fu * T(g10)) +
                fv * ((one - fu) * T(g01) + fu * T(g11)) - T(reference);
  const double a = u0 - iu;
  const double b = v0 - iv;
  *dg_du = (1.0 - b) * (g10 - g00) + b * (g11 - g01);
  *dg_dv = (1.0 - a) * (g01 - g00) + a * (g11 - g10);
  if (cell != nullptr) *cell = index;
  return true;
}

}  // namespace internal

struct PhotometricResidual {
  static constexpr int kNumResiduals = 1;

  // Frames are not owned and must outlive the functor; both need gradients.
  // gain: the pair's exposure ratio (EstimatePhotometricGain).
  PhotometricResidual(const DenseFrame* frame_i, const DenseFrame* frame_j,
                      std::size_t pixel_j,
                      const DenseResidualOptions& options = {},
                      double gain = 1.0);

  template <typename T>
  bool operator()(const T* world_from_cam_i, const T* world_from_cam_j,
                  T* residual) const {
    residual[0] = T(0.0);
    if (!valid_j) return true;
    const Eigen::Matrix<T, 3, 1> q = internal::TransformIntoCamI(
        world_from_cam_i, world_from_cam_j, point_in_cam_j,
        static_cast<Eigen::Matrix<T, 3, 1>*>(nullptr));
    double dg_du = 0.0;
    double dg_dv = 0.0;
    internal::Photometric(*frame_i, q, reference, options, residual, &dg_du,
                          &dg_dv);
    return true;
  }

  // AutoDiffCostFunction<PhotometricResidual, 1, 7, 7>; caller owns it.
  static ceres::CostFunction* Create(const DenseFrame* frame_i,
                                     const DenseFrame* frame_j,
                                     std::size_t pixel_j,
                                     const DenseResidualOptions& options = {},
                                     double gain = 1.0);

  const DenseFrame* frame_i;
  const DenseFrame* frame_j;
  const std::size_t pixel_j;
  const DenseResidualOptions options;
  bool valid_j = false;
  Eigen::Vector3d point_in_cam_j = Eigen::Vector3d::Zero();
  double reference = 0.0;  // gain * S_j(k)
};

// Analytic sibling (1x6 Jacobians, nullable, left tangent):
//   dr/d. = [dG/du dG/dv] * dpi/dq * dq/d.   (dq/d. as in
//   PointToPlaneResidualAnalytic), dpi/dq = [fx/z 0 -fx x/z^2; 0 fy/z -fy
//   y/z^2].
struct PhotometricResidualAnalytic {
  static constexpr int kNumResiduals = 1;

  PhotometricResidualAnalytic(const DenseFrame* frame_i,
                              const DenseFrame* frame_j, std::size_t pixel_j,
                              const DenseResidualOptions& options = {},
                              double gain = 1.0)
      : functor(frame_i, frame_j, pixel_j, options, gain) {}

  bool Evaluate(const double* world_from_cam_i, const double* world_from_cam_j,
                double* residual, double* jacobian_i, double* jacobian_j) const;

  const PhotometricResidual functor;
};

// Pair path (dense_pair.h): the residuals of pixels `pixels_j` of frame j
// against frame i in one loop, per pixel the maths (and the validity) of
// PhotometricResidual, and the factor rows u = [w x g ; g], g = dr/dw =
// R_i dpi/dq^T [dS/du dS/dv]^T. Frames are not owned, must outlive this
// object and both need gradients (else every row is invalid).
class PhotometricPairAnalytic {
 public:
  PhotometricPairAnalytic(const DenseFrame* frame_i, const DenseFrame* frame_j,
                          const DenseResidualOptions& options = {},
                          double gain = 1.0)
      : frame_i_(frame_i), frame_j_(frame_j), options_(options), gain_(gain) {}

  // As PointToPlanePairAnalytic::Evaluate; the association of a row is the
  // top-left pixel of its bilinear cell in frame i. Frozen, the residual is
  // the bilinear interpolation of that cell (extended linearly beyond it) at
  // the projection, without the image-bounds and occlusion gates; a
  // projection behind camera i is invalid.
  void Evaluate(const double* world_from_cam_i, const double* world_from_cam_j,
                const int* pixels_j, int num_rows,
                const DenseAssociation* frozen, double* residuals, double* u,
                DenseAssociation* association) const;

  // The autodiff functor of row pixel_j (PhotometricResidual::Create).
  ceres::CostFunction* CreateCostFunction(std::size_t pixel_j) const {
    return PhotometricResidual::Create(frame_i_, frame_j_, pixel_j, options_,
                                       gain_);
  }

 private:
  const DenseFrame* frame_i_;
  const DenseFrame* frame_j_;
  DenseResidualOptions options_;
  double gain_;
};

// The exposure ratio of a pair at the given poses: the sum of S_i over the
// sum of S_j at the valid rows of pixels_j (PhotometricResidual's
// association and gates); 1 with fewer than kMinPhotometricGainRows valid
// rows or a ratio outside [1 / kMaxPhotometricGain, kMaxPhotometricGain].
constexpr int kMinPhotometricGainRows = 50;
constexpr double kMaxPhotometricGain = 2.0;
double EstimatePhotometricGain(const DenseFrame& frame_i,
                               const DenseFrame& frame_j,
                               const double* world_from_cam_i,
                               const double* world_from_cam_j,
                               const int* pixels_j, int num_rows,
                               const DenseResidualOptions& options);

}  // namespace bundle

#endif  // RESIDUALS_PHOTOMETRIC_RESIDUAL_H_
