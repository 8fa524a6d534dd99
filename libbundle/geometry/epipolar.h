// Epipolar geometry of a calibrated pair: a depth-free check of a relative
// pose against the images alone.
//
// For pinhole pixels x_i, x_j (homogeneous, undistorted) of one scene point
// seen by cameras i and j with cam_i_from_cam_j = (R, t), the fundamental
// matrix F = K^-T [t]x R K^-1 gives x_i^T F x_j = 0. The Sampson distance
// (Hartley & Zisserman, 2nd ed., eq. 11.9)
//
//   |x_i^T F x_j| / sqrt((F x_j)_1^2 + (F x_j)_2^2 + (F^T x_i)_1^2 + (F^T
//   x_i)_2^2)
//
// is the first-order approximation of the smallest total shift (pixels, of
// both points together) that puts the two pixels on corresponding epipolar
// lines. It does not depend on the length of t, only on its direction, and
// not on any depth: a pose estimated from depth (Kabsch on lifted keypoints)
// and a reference pose (motion capture) can be compared on image evidence
// that neither used.
#ifndef LIBBUNDLE_GEOMETRY_EPIPOLAR_H_
#define LIBBUNDLE_GEOMETRY_EPIPOLAR_H_

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/eigen_types.h"
#include "libbundle/geometry/pose.h"

namespace bundle {

// F with x_i^T F x_j = 0, for pixels of `camera` (its pinhole model; the
// distortion is ignored: the pixels are those of the undistorted images).
Eigen::Matrix3d FundamentalMatrix(const CameraIntrinsics& camera,
                                  const Pose3d& cam_i_from_cam_j);

// Sampson distance of the match (pixel_i, pixel_j) under F, pixels. NaN when
// it is undefined (F = 0: no translation, so no epipolar geometry; or both
// pixels at an epipole).
double SampsonDistance(const Eigen::Matrix3d& fundamental,
                       const Vector2d& pixel_i, const Vector2d& pixel_j);

}  // namespace bundle

#endif  // LIBBUNDLE_GEOMETRY_EPIPOLAR_H_
