#include "libbundle/frames/depth_timing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "libbundle/frames/frame.h"
#include "libbundle/util/validation.h"

namespace bundle {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Depth of `dense` at (u, v): bilinear in inverse depth where the four
// neighbours are valid and agree within max_jump * depth, else the nearest
// pixel's. False outside the image or where the depth used is invalid.
bool SampleDepthAt(const DenseFrame& dense, double u, double v, double max_jump,
                   double* depth) {
  const double nu = std::round(u);
  const double nv = std::round(v);
  if (!(nu >= 0.0 && nv >= 0.0 && nu <= dense.width - 1 &&
        nv <= dense.height - 1)) {
    return false;
  }
  if (u >= 0.0 && v >= 0.0 && u <= dense.width - 1 && v <= dense.height - 1 &&
      dense.width >= 2 && dense.height >= 2) {
    const int iu = std::min(static_cast<int>(std::floor(u)), dense.width - 2);
    const int iv = std::min(static_cast<int>(std::floor(v)), dense.height - 2);
    const size_t i00 = dense.Index(iu, iv);
    const size_t indices[4] = {i00, i00 + 1, i00 + dense.width,
                               i00 + dense.width + 1};
    bool valid = true;
    float low = std::numeric_limits<float>::infinity();
    float high = 0.0f;
    for (const size_t i : indices) {
      if (!dense.HasValidDepth(i)) {
        valid = false;
        break;
      }
      low = std::min(low, dense.depth[i]);
      high = std::max(high, dense.depth[i]);
    }
    if (valid && high - low <= max_jump * low) {
      // Inverse depth is affine in the pixel coordinates on a plane, so
      // interpolating it is exact there.
      const double fu = u - iu;
      const double fv = v - iv;
      const double inverse =
          (1.0 - fv) * ((1.0 - fu) / dense.depth[indices[0]] +
                        fu / dense.depth[indices[1]]) +
          fv * ((1.0 - fu) / dense.depth[indices[2]] +
                fu / dense.depth[indices[3]]);
      *depth = 1.0 / inverse;
      return true;
    }
  }
  const size_t nearest =
      dense.Index(static_cast<int>(nu), static_cast<int>(nv));
  if (!dense.HasValidDepth(nearest)) return false;
  *depth = dense.depth[nearest];
  return true;
}

}  // namespace

bool DepthTimingOptions::Validate(std::string* error) const {
  if (!(max_offset_s > 0.0) || !std::isfinite(max_offset_s)) {
    return ValidationError(error, "max_offset_s", max_offset_s,
                           "must be > 0 and finite");
  }
  if (!(min_offset_s >= 0.0) || !(min_offset_s < max_offset_s)) {
    return ValidationError(error, "min_offset_s", min_offset_s,
                           "must be >= 0 and < max_offset_s (" +
                               std::to_string(max_offset_s) + ")");
  }
  if (!(max_neighbor_dt_s > 0.0) || !std::isfinite(max_neighbor_dt_s)) {
    return ValidationError(error, "max_neighbor_dt_s", max_neighbor_dt_s,
                           "must be > 0 and finite");
  }
  if (!(max_depth_jump >= 0.0) || !std::isfinite(max_depth_jump)) {
    return ValidationError(error, "max_depth_jump", max_depth_jump,
                           "must be >= 0 and finite");
  }
  if (!(min_ray_normal_cos >= 0.0 && min_ray_normal_cos <= 1.0)) {
    return ValidationError(error, "min_ray_normal_cos", min_ray_normal_cos,
                           "must be in [0, 1]");
  }
  if (!(std::abs(offset_correction_s) < max_offset_s)) {
    return ValidationError(error, "offset_correction_s", offset_correction_s,
                           "must be finite and within +-max_offset_s (" +
                               std::to_string(max_offset_s) + ")");
  }
  if (!(estimate_max_correction_s > 0.0) ||
      !(estimate_max_correction_s <= max_offset_s)) {
    return ValidationError(error, "estimate_max_correction_s",
                           estimate_max_correction_s,
                           "must be > 0 and <= max_offset_s (" +
                               std::to_string(max_offset_s) + ")");
  }
  if (!(estimate_step_s > 0.0) ||
      !(estimate_max_correction_s / estimate_step_s >= 1.0 &&
        estimate_max_correction_s / estimate_step_s <= 100.0)) {
    return ValidationError(error, "estimate_step_s", estimate_step_s,
                           "must be > 0 and give 1 to 100 steps each side "
                           "of estimate_max_correction_s (" +
                               std::to_string(estimate_max_correction_s) + ")");
  }
  if (!(estimate_min_correction_s >= 0.0) ||
      !(estimate_min_correction_s < estimate_max_correction_s)) {
    return ValidationError(error, "estimate_min_correction_s",
                           estimate_min_correction_s,
                           "must be >= 0 and < estimate_max_correction_s (" +
                               std::to_string(estimate_max_correction_s) + ")");
  }
  if (estimate_pilot_chunks < 1) {
    return ValidationError(error, "estimate_pilot_chunks",
                           estimate_pilot_chunks, "must be >= 1");
  }
  return true;
}

double CorrectedDepthOffset(const Frame& frame,
                            const DepthTimingOptions& options) {
  return frame.depth_timestamp - frame.timestamp + options.offset_correction_s;
}

Pose3d ColorFromDepthCamera(const Pose3d& cam_a_from_cam_b, double dt_ab_s,
                            double depth_minus_color_s) {
  const Vector6d xi = cam_a_from_cam_b.Log();
  return Pose3d::Exp(xi * (depth_minus_color_s / dt_ab_s));
}

std::vector<std::optional<Pose3d>> EstimateColorFromDepth(
    const std::vector<const Frame*>& frames,
    const std::vector<std::optional<Pose3d>>& world_from_cam,
    const DepthTimingOptions& options) {
  const int n = static_cast<int>(frames.size());
  if (static_cast<int>(world_from_cam.size()) != n) {
    return std::vector<std::optional<Pose3d>>(n);
  }
  // A missing frame is a frame without a pose: never estimated, never used
  // as a neighbour.
  std::vector<FrameTimestamps> timestamps(n);
  std::vector<std::optional<Pose3d>> poses(n);
  for (int k = 0; k < n; ++k) {
    if (frames[k] == nullptr) continue;
    timestamps[k] = {frames[k]->timestamp, frames[k]->depth_timestamp};
    poses[k] = world_from_cam[k];
  }
  return EstimateColorFromDepth(timestamps, poses, options);
}

std::vector<std::optional<Pose3d>> EstimateColorFromDepth(
    const std::vector<FrameTimestamps>& frames,
    const std::vector<std::optional<Pose3d>>& world_from_cam,
    const DepthTimingOptions& options) {
  const int n = static_cast<int>(frames.size());
  std::vector<std::optional<Pose3d>> result(n);
  if (!options.compensate || static_cast<int>(world_from_cam.size()) != n) {
    return result;
  }
  for (int k = 0; k < n; ++k) {
    if (!world_from_cam[k]) continue;
    const double offset =
        frames[k].depth_s - frames[k].color_s + options.offset_correction_s;
    if (!(std::abs(offset) >= options.min_offset_s &&
          std::abs(offset) <= options.max_offset_s)) {
      continue;
    }
    auto usable = [&](int j) {
      return world_from_cam[j] &&
             std::abs(frames[j].color_s - frames[k].color_s) <=
                 options.max_neighbor_dt_s;
    };
    int before = -1;
    for (int j = k - 1; j >= 0; --j) {
      if (usable(j)) {
        before = j;
        break;
      }
    }
    int after = -1;
    for (int j = k + 1; j < n; ++j) {
      if (usable(j)) {
        after = j;
        break;
      }
    }
    const int a = before >= 0 ? before : k;
    const int b = after >= 0 ? after : k;
    const double dt = frames[b].color_s - frames[a].color_s;
    if (a == b || !(dt > 1e-6)) continue;
    result[k] = ColorFromDepthCamera(
        world_from_cam[a]->Inverse() * *world_from_cam[b], dt, offset);
  }
  return result;
}

Vector3d RelocateLiftedPoint(const CameraIntrinsics& camera,
                             const Eigen::Vector2f& pixel,
                             const Vector3d& point_in_depth_cam,
                             const Vector3f& normal_in_depth_cam,
                             const Pose3d& color_from_depth,
                             const DepthTimingOptions& options) {
  const Vector3d moved = color_from_depth * point_in_depth_cam;
  const Vector3d ray =
      camera.Unproject<double>(pixel.x(), pixel.y(), 1.0);  // z = 1
  if (normal_in_depth_cam.allFinite() &&
      normal_in_depth_cam.squaredNorm() > 0.0f) {
    const Vector3d normal =
        color_from_depth.rotation() * normal_in_depth_cam.cast<double>();
    const double along = normal.dot(ray);
    if (std::abs(along) >=
        options.min_ray_normal_cos * normal.norm() * ray.norm()) {
      const double scale = normal.dot(moved) / along;
      if (scale > 0.0) return ray * scale;
    }
  }
  return ray * moved.z();
}

DenseFrame WarpDenseFrame(const DenseFrame& dense,
                          const Pose3d& color_from_depth,
                          const DepthTimingOptions& options) {
  DenseFrame warped = dense;
  const CameraIntrinsics& camera = dense.camera;
  const bool has_normals =
      static_cast<int>(dense.normals.size()) == dense.NumPixels();
  const Eigen::Matrix3d rotation = color_from_depth.rotation().matrix();
  constexpr int kMaxSteps = 6;
  constexpr double kTolerance = 1e-3;  // pixels
  for (int v = 0; v < dense.height; ++v) {
    for (int u = 0; u < dense.width; ++u) {
      const size_t index = dense.Index(u, v);
      warped.depth[index] = 0.0f;
      if (has_normals) warped.normals[index] = Vector3f::Constant(kNaN);
      // Fixed point: the depth pixel q whose lifted, moved point projects to
      // (u, v) in the colour-time camera.
      double qu = u;
      double qv = v;
      bool found = false;
      Vector3d point;
      for (int step = 0; step < kMaxSteps; ++step) {
        double depth = 0.0;
        if (!SampleDepthAt(dense, qu, qv, options.max_depth_jump, &depth)) {
          break;
        }
        point = color_from_depth * camera.Unproject<double>(qu, qv, depth);
        if (!(point.z() > 0.0)) break;
        const double pu = camera.fx * point.x() / point.z() + camera.cx;
        const double pv = camera.fy * point.y() / point.z() + camera.cy;
        const double du = u - pu;
        const double dv = v - pv;
        if (du * du + dv * dv < kTolerance * kTolerance) {
          found = true;
          break;
        }
        qu += du;
        qv += dv;
      }
      if (!found) continue;
      warped.depth[index] = static_cast<float>(point.z());
      if (has_normals) {
        const int nu = static_cast<int>(std::round(qu));
        const int nv = static_cast<int>(std::round(qv));
        if (dense.InImage(nu, nv) &&
            dense.HasValidNormal(dense.Index(nu, nv))) {
          warped.normals[index] =
              (rotation * dense.NormalInCam(dense.Index(nu, nv))).cast<float>();
        }
      }
    }
  }
  return warped;
}

std::vector<Vector3d> RelocatedKeypointPoints(
    const Frame& frame, const Pose3d& color_from_depth,
    const DepthTimingOptions& options) {
  const DenseFrame& dense = frame.dense;
  const bool has_normals =
      dense.NumPixels() > 0 &&
      static_cast<int>(dense.normals.size()) == dense.NumPixels() &&
      frame.camera.width > 0 && frame.camera.height > 0;
  const double sx =
      has_normals ? static_cast<double>(dense.width) / frame.camera.width : 0.0;
  const double sy =
      has_normals ? static_cast<double>(dense.height) / frame.camera.height
                  : 0.0;
  std::vector<Vector3d> points;
  points.reserve(frame.keypoints.size());
  for (const Keypoint& keypoint : frame.keypoints) {
    Vector3f normal = Vector3f::Constant(kNaN);
    if (has_normals) {
      const int u =
          static_cast<int>(std::round((keypoint.pixel.x() + 0.5) * sx - 0.5));
      const int v =
          static_cast<int>(std::round((keypoint.pixel.y() + 0.5) * sy - 0.5));
      if (dense.InImage(u, v)) normal = dense.normals[dense.Index(u, v)];
    }
    points.push_back(RelocateLiftedPoint(frame.camera, keypoint.pixel,
                                         keypoint.point_in_cam, normal,
                                         color_from_depth, options));
  }
  return points;
}

void CompensateDepthTime(const Pose3d& color_from_depth,
                         const DepthTimingOptions& options, Frame* frame) {
  const std::vector<Vector3d> points =
      RelocatedKeypointPoints(*frame, color_from_depth, options);
  for (size_t k = 0; k < points.size(); ++k) {
    frame->keypoints[k].point_in_cam = points[k];
  }
  if (frame->dense.NumPixels() > 0) {
    frame->dense = WarpDenseFrame(frame->dense, color_from_depth, options);
  }
  frame->depth_timestamp = frame->timestamp - options.offset_correction_s;
}

}  // namespace bundle
