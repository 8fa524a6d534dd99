#include "libbundle/bundling/internal/frame_links.h"

#include <algorithm>
#include <cmath>

#include "libbundle/correspondences/correspondence_filter.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace internal {

bool VerifyRelativePose(const DenseFrame& source, const DenseFrame& target,
                        const Pose3d& target_from_source,
                        const BundlingOptions& options, std::string* why) {
  const FilterOptions& filters = options.front_end.filters;
  for (int direction = 0; direction < 2; ++direction) {
    const DenseVerification v =
        direction == 0
            ? VerifyDense(source, target, target_from_source, filters)
            : VerifyDense(target, source, target_from_source.Inverse(),
                          filters);
    if (v.valid_fraction < options.verify_min_valid_fraction ||
        v.rms_distance > options.verify_max_error) {
      if (why != nullptr) {
        *why = "dense check: " + std::to_string(v.num_consistent) + " of " +
               std::to_string(v.num_valid) + " pixels consistent (fraction " +
               FormatDouble(v.valid_fraction, 3) + ", limit " +
               FormatDouble(options.verify_min_valid_fraction, 3) + "), rms " +
               FormatDouble(v.rms_distance, 3) + " m (limit " +
               FormatDouble(options.verify_max_error, 3) + ")";
      }
      return false;
    }
  }
  return true;
}

double ValidDepthFraction(const DenseFrame& dense) {
  if (dense.NumPixels() == 0) return 0.0;
  int valid = 0;
  for (int i = 0; i < dense.NumPixels(); ++i) valid += dense.HasValidDepth(i);
  return static_cast<double>(valid) / dense.NumPixels();
}

double ViewAngleDeg(const Pose3d& a, const Pose3d& b) {
  const Vector3d za = a.RotationMatrix().col(2);
  const Vector3d zb = b.RotationMatrix().col(2);
  return std::acos(std::clamp(za.dot(zb), -1.0, 1.0)) * 180.0 / M_PI;
}

std::vector<Vector3d> DenseGridPoints(const DenseFrame& dense, int count) {
  std::vector<int> valid;
  for (int i = 0; i < dense.NumPixels(); ++i) {
    if (dense.HasValidDepth(i)) valid.push_back(i);
  }
  std::vector<Vector3d> points;
  if (valid.empty() || count <= 0) return points;
  const int take = std::min<int>(count, static_cast<int>(valid.size()));
  for (int q = 0; q < take; ++q) {
    const size_t at = (static_cast<size_t>(q) * valid.size()) / take;
    points.push_back(dense.PointInCam(valid[at]));
  }
  return points;
}

std::vector<Vector3d> LinkPoints(const Frame& frame, int count) {
  std::vector<Vector3d> points;
  for (const Keypoint& k : frame.keypoints) {
    if (static_cast<int>(points.size()) >= count) break;
    points.push_back(k.point_in_cam);
  }
  if (static_cast<int>(points.size()) < count) {
    for (const Vector3d& p : DenseGridPoints(
             frame.dense, count - static_cast<int>(points.size()))) {
      points.push_back(p);
    }
  }
  return points;
}

StatusOr<IcpFrame> IcpFrameOf(const DenseFrame& dense,
                              const BundlingOptions& options) {
  const cv::Mat depth(dense.height, dense.width, CV_32FC1,
                      const_cast<float*>(dense.depth.data()));
  return BuildIcpFrame(depth, cv::Mat(), dense.camera, options.icp.num_levels,
                       cv::Mat(),
                       options.front_end.frames.dense.max_normal_depth_jump);
}

bool AlignByIcp(const IcpFrame& source, const IcpFrame& target,
                const BundlingOptions& options, Pose3d* target_from_source,
                std::string* why) {
  Pose3d pose = *target_from_source;
  StatusOr<IcpSummary> icp = AlignFrames(source, target, options.icp, &pose);
  if (!icp.ok()) {
    *why = "ICP: " + icp.status().message();
    return false;
  }
  if (!icp->usable()) {
    *why = "ICP " + std::string(IcpTerminationName(icp->termination)) + ": " +
           icp->message;
    return false;
  }
  *target_from_source = pose;
  return true;
}

}  // namespace internal
}  // namespace bundle
