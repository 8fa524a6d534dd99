#include "libbundle/registration/icp_frame.h"

#include <limits>
#include <string>

#include <opencv2/imgproc.hpp>

#include "libbundle/frames/depth_filter.h"
#include "libbundle/registration/internal/level_points.h"

namespace bundle {
namespace {

// BuildIcpFrame's argument checks.
Status CheckFrameInput(const cv::Mat& depth, const cv::Mat& color,
                       const CameraIntrinsics& camera, int num_levels,
                       const cv::Mat& normals) {
  std::string error;
  if (!camera.Validate(&error)) return InvalidArgument("camera: " + error);
  if (num_levels < 1) {
    return InvalidArgument("num_levels = " + std::to_string(num_levels) +
                           "; must be >= 1");
  }
  if (depth.type() != CV_32FC1 || depth.cols != camera.width ||
      depth.rows != camera.height) {
    return InvalidArgument("depth must be CV_32FC1 of the camera's size " +
                           std::to_string(camera.width) + "x" +
                           std::to_string(camera.height));
  }
  if (!color.empty() &&
      (color.type() != CV_8UC3 || color.size() != depth.size()))
    return InvalidArgument("colour must be CV_8UC3 of the depth's size");
  if (!normals.empty() &&
      (normals.type() != CV_32FC3 || normals.size() != depth.size()))
    return InvalidArgument("normals must be CV_32FC3 of the depth's size");
  if ((camera.width % (1 << (num_levels - 1))) != 0 ||
      (camera.height % (1 << (num_levels - 1))) != 0) {
    return InvalidArgument("image size " + std::to_string(camera.width) + "x" +
                           std::to_string(camera.height) +
                           " does not halve into " +
                           std::to_string(num_levels) + " levels");
  }
  return Status::Ok();
}

// Given normals (ray-cast ones mark misses with 0 or NaN) with NaN wherever
// the normal or the vertex is missing.
cv::Mat CleanNormals(const cv::Mat& normals, const cv::Mat& vertices) {
  cv::Mat cleaned = normals.clone();
  for (int v = 0; v < cleaned.rows; ++v) {
    cv::Vec3f* row = cleaned.ptr<cv::Vec3f>(v);
    const cv::Vec3f* vrow = vertices.ptr<cv::Vec3f>(v);
    for (int u = 0; u < cleaned.cols; ++u) {
      if (!IsValidMapEntry(row[u]) || row[u].dot(row[u]) < 0.25f ||
          !IsValidMapEntry(vrow[u])) {
        row[u] = cv::Vec3f::all(std::numeric_limits<float>::quiet_NaN());
      }
    }
  }
  return cleaned;
}

// The level's intensity and its central-difference gradients (NaN on the
// border).
void SetIntensity(const cv::Mat& gray, IcpLevel* level) {
  level->intensity = gray;
  cv::Mat gx(gray.size(), CV_32F), gy(gray.size(), CV_32F);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int w = gray.cols, h = gray.rows;
  for (int v = 0; v < h; ++v) {
    const float* row = gray.ptr<float>(v);
    float* gxr = gx.ptr<float>(v);
    float* gyr = gy.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      if (u == 0 || v == 0 || u == w - 1 || v == h - 1) {
        gxr[u] = gyr[u] = nan;
        continue;
      }
      gxr[u] = 0.5f * (row[u + 1] - row[u - 1]);
      gyr[u] = 0.5f * (gray.ptr<float>(v + 1)[u] - gray.ptr<float>(v - 1)[u]);
    }
  }
  level->gradient_x = gx;
  level->gradient_y = gy;
}

// The grey pyramid of a BGR image, intensity in [0, 1].
std::vector<cv::Mat> GrayPyramid(const cv::Mat& color, int num_levels) {
  cv::Mat gray8, gray;
  cv::cvtColor(color, gray8, cv::COLOR_BGR2GRAY);
  gray8.convertTo(gray, CV_32F, 1.0 / 255.0);
  return BuildPyramid(gray, num_levels, false);
}

}  // namespace

StatusOr<IcpFrame> BuildIcpFrame(const cv::Mat& depth, const cv::Mat& color,
                                 const CameraIntrinsics& camera, int num_levels,
                                 const cv::Mat& normals,
                                 double max_normal_depth_jump) {
  const Status input =
      CheckFrameInput(depth, color, camera, num_levels, normals);
  if (!input.ok()) return input;
  const CameraIntrinsics pinhole = camera.Undistorted();
  const std::vector<cv::Mat> depths = BuildPyramid(depth, num_levels, true);
  std::vector<cv::Mat> grays;
  if (!color.empty()) grays = GrayPyramid(color, num_levels);
  IcpFrame frame;
  frame.levels.resize(num_levels);
  for (int l = 0; l < num_levels; ++l) {
    IcpLevel& level = frame.levels[l];
    level.camera =
        l == 0 ? pinhole : pinhole.Scaled(depths[l].cols, depths[l].rows);
    level.vertices = ComputeVertexMap(depths[l], level.camera);
    level.normals =
        l == 0 && !normals.empty()
            ? CleanNormals(normals, level.vertices)
            : ComputeNormalMap(level.vertices, max_normal_depth_jump);
    if (!grays.empty()) SetIntensity(grays[l], &level);
  }
  return frame;
}

IcpPointCloud PointCloudOf(const IcpLevel& level) {
  IcpPointCloud cloud;
  internal::CollectLevel(level, &cloud.points, &cloud.normals, nullptr,
                         nullptr);
  return cloud;
}

}  // namespace bundle
