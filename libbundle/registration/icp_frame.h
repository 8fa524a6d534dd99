// The input of dense alignment: a depth frame as a coarse-to-fine pyramid of
// vertex, normal and intensity maps (KinectFusion, Newcombe et al. 2011,
// section 3.2), or an unstructured point cloud with normals.
#ifndef LIBBUNDLE_REGISTRATION_ICP_FRAME_H_
#define LIBBUNDLE_REGISTRATION_ICP_FRAME_H_

#include <cmath>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/eigen_types.h"
#include "libbundle/util/status.h"

namespace bundle {

// An entry of a vertex or normal map is valid when all its components are
// finite (NaN marks invalid).
inline bool IsValidMapEntry(const cv::Vec3f& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
inline Vector3d MapEntryToVector(const cv::Vec3f& v) {
  return Vector3d(v[0], v[1], v[2]);
}

// One pyramid level of a depth frame, in its camera's frame.
struct IcpLevel {
  CameraIntrinsics camera;  // pinhole camera of this level
  cv::Mat vertices;         // CV_32FC3 metres; NaN = invalid
  cv::Mat normals;          // CV_32FC3 unit, towards the camera; NaN = invalid
  // CV_32FC1 intensity in [0, 1] and its central-difference gradients (per
  // pixel, NaN on the border); all empty when the frame has no colour.
  cv::Mat intensity;
  cv::Mat gradient_x;
  cv::Mat gradient_y;
};

struct IcpFrame {
  std::vector<IcpLevel> levels;  // level 0 = input resolution
  bool has_intensity() const {
    return !levels.empty() && !levels[0].intensity.empty();
  }
};

// Builds the pyramid of a depth map (CV_32FC1 metres, 0/NaN invalid, size of
// `camera`) and optional colour (CV_8UC3 BGR of the same size, or empty):
// depth halved by block median (DownsampleDepth), vertex and normal maps per
// level (ComputeVertexMap, ComputeNormalMap), grey intensity by cv::pyrDown.
// `normals` (CV_32FC3, same size, or empty) replaces level 0's computed
// normals, e.g. the ray-cast normals of a TSDF. InvalidArgument for bad
// types, sizes, camera or num_levels < 1, or a size that does not halve.
StatusOr<IcpFrame> BuildIcpFrame(const cv::Mat& depth, const cv::Mat& color,
                                 const CameraIntrinsics& camera, int num_levels,
                                 const cv::Mat& normals = cv::Mat(),
                                 double max_normal_depth_jump = 0.1);

// An unstructured point cloud for nearest-neighbour ICP.
struct IcpPointCloud {
  std::vector<Vector3d> points;   // metres
  std::vector<Vector3d> normals;  // unit; same size as points
};

// The valid points and normals of one level.
IcpPointCloud PointCloudOf(const IcpLevel& level);

}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_ICP_FRAME_H_
