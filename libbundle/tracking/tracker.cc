#include "libbundle/tracking/tracker.h"

#include <cmath>
#include <sstream>

#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include "libbundle/util/timer.h"
#include "libbundle/util/validation.h"

namespace bundle {

const char* TrackingModeName(TrackingMode mode) {
  return EnumToName(kTrackingModeNames, mode);
}

bool TrackingModeFromString(const std::string& name, TrackingMode* mode) {
  return EnumFromName(kTrackingModeNames, name, mode);
}

bool TrackerOptions::Validate(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  std::string child_error;
  if (!ValidateChild(depth.Validate(&child_error), "tracking.depth.",
                     child_error, error)) {
    return false;
  }
  if (!ValidateChild(icp.Validate(&child_error), "tracking.icp.", child_error,
                     error)) {
    return false;
  }
  if (!tsdf.Validate(error)) return false;
  if (!raycast.Validate(error)) {
    // RaycastOptions names its keys "raycast.<field>"; here they are
    // tracking.raycast.<field>.
    if (error != nullptr && error->rfind("raycast.", 0) == 0) {
      *error = "tracking." + *error;
    }
    return false;
  }
  if (downsample_levels < 0) {
    return fail("tracking.downsample_levels = " +
                std::to_string(downsample_levels) + "; must be >= 0");
  }
  if (!(max_translation > 0)) {
    std::ostringstream out;
    out << "tracking.max_translation = " << max_translation << "; must be > 0";
    return fail(out.str());
  }
  if (!(max_rotation_deg > 0)) {
    std::ostringstream out;
    out << "tracking.max_rotation_deg = " << max_rotation_deg
        << "; must be > 0";
    return fail(out.str());
  }
  if (max_consecutive_lost < 0) {
    return fail("tracking.max_consecutive_lost = " +
                std::to_string(max_consecutive_lost) +
                "; must be >= 0 (0 = never stop)");
  }
  return true;
}

Tracker::Tracker(const TrackerOptions& options, const CameraIntrinsics& camera,
                 const Pose3d& world_from_first_cam)
    : options_(options),
      camera_(camera.Undistorted()),
      volume_(options.tsdf),
      world_from_initial_(world_from_first_cam) {
  std::string error;
  CHECK(options.Validate(&error)) << error;
  CHECK(camera.Validate(&error)) << error;
  track_camera_ = camera_;
  for (int l = 0; l < options.downsample_levels; ++l) {
    track_camera_ =
        track_camera_.Scaled(track_camera_.width / 2, track_camera_.height / 2);
  }
}

StatusOr<TrackedFrame> Tracker::Track(const cv::Mat& depth,
                                      const cv::Mat& color) {
  Timer timer;
  if (depth.type() != CV_32FC1 || depth.cols != camera_.width ||
      depth.rows != camera_.height) {
    return InvalidArgument("depth must be CV_32FC1 of " +
                           std::to_string(camera_.width) + "x" +
                           std::to_string(camera_.height));
  }
  if (!color.empty() &&
      (color.type() != CV_8UC3 || color.size() != depth.size())) {
    return InvalidArgument("colour must be CV_8UC3 of the depth's size");
  }
  const bool want_intensity =
      options_.icp.color_weight > 0 || options_.icp.max_color_difference < 1.0;
  if (options_.icp.color_weight > 0 && color.empty()) {
    return InvalidArgument("tracking.icp.color_weight > 0 needs colour images");
  }
  const int num_threads = options_.icp.num_threads;
  cv::Mat track_depth = FilterDepth(depth, options_.depth, num_threads);
  cv::Mat track_color = want_intensity ? color : cv::Mat();
  for (int l = 0; l < options_.downsample_levels; ++l) {
    track_depth = DownsampleDepth(track_depth, track_depth.cols / 2,
                                  track_depth.rows / 2);
    if (!track_color.empty()) {
      cv::Mat half;
      cv::pyrDown(track_color, half,
                  cv::Size(track_color.cols / 2, track_color.rows / 2));
      track_color = half;
    }
  }
  StatusOr<IcpFrame> source = BuildIcpFrame(
      track_depth, track_color, track_camera_, options_.icp.num_levels);
  if (!source.ok()) return source.status();

  TrackedFrame result;
  const int frame_index = num_frames_++;
  auto integrate = [&](const Pose3d& world_from_cam) -> Status {
    if (options_.mode != TrackingMode::kFrameToModel) return Status::Ok();
    Timer integrate_timer;
    const cv::Mat gated =
        GateDepth(depth, options_.depth.min_depth, options_.depth.max_depth);
    BUNDLE_RETURN_IF_ERROR(
        volume_.Integrate(gated, color, camera_, world_from_cam));
    result.integrate_seconds = integrate_timer.ElapsedSeconds();
    return Status::Ok();
  };

  if (!has_reference_) {
    result.valid = true;
    result.first = true;
    result.world_from_cam = world_from_initial_;
    BUNDLE_RETURN_IF_ERROR(integrate(result.world_from_cam));
    world_from_reference_ = result.world_from_cam;
    last_motion_ = Pose3d::Identity();
    reference_ = std::move(*source);
    has_reference_ = true;
    result.seconds = timer.ElapsedSeconds();
    return result;
  }

  IcpFrame model;
  const IcpFrame* target = &reference_;
  if (options_.mode == TrackingMode::kFrameToModel) {
    Timer raycast_timer;
    StatusOr<RaycastImages> images = Raycast(
        volume_, track_camera_, world_from_reference_, options_.raycast);
    if (!images.ok()) return images.status();
    StatusOr<IcpFrame> built =
        BuildIcpFrame(images->depth, want_intensity ? images->color : cv::Mat(),
                      track_camera_, options_.icp.num_levels, images->normals);
    if (!built.ok()) return built.status();
    model = std::move(*built);
    target = &model;
    result.raycast_seconds = raycast_timer.ElapsedSeconds();
  }

  Pose3d reference_from_cam =
      options_.constant_velocity ? last_motion_ : Pose3d::Identity();
  Timer icp_timer;
  StatusOr<IcpSummary> summary =
      AlignFrames(*source, *target, options_.icp, &reference_from_cam);
  if (!summary.ok()) return summary.status();
  result.icp = *summary;
  result.icp_seconds = icp_timer.ElapsedSeconds();

  const double moved = reference_from_cam.translation().norm();
  const double turned = RotationAngle(reference_from_cam) * 180.0 / M_PI;
  std::ostringstream why;
  if (!summary->usable()) {
    why << "frame " << frame_index << ": ICP failed: " << summary->message;
  } else if (moved > options_.max_translation ||
             turned > options_.max_rotation_deg) {
    why << "frame " << frame_index << ": implausible motion " << moved
        << " m / " << turned
        << " deg (tracking.max_translation = " << options_.max_translation
        << ", tracking.max_rotation_deg = " << options_.max_rotation_deg << ")";
  }
  result.message = why.str();
  if (!result.message.empty()) {
    result.valid = false;
    result.consecutive_lost = ++consecutive_lost_;
    if (options_.max_consecutive_lost > 0 &&
        consecutive_lost_ >= options_.max_consecutive_lost) {
      result.stop = true;
      result.message += "; " + std::to_string(consecutive_lost_) +
                        " frames lost in a row (tracking.max_consecutive_lost"
                        " = " +
                        std::to_string(options_.max_consecutive_lost) +
                        "): cannot recover from the last good pose";
    }
    result.seconds = timer.ElapsedSeconds();
    return result;
  }
  result.valid = true;
  consecutive_lost_ = 0;
  result.world_from_cam = world_from_reference_ * reference_from_cam;
  result.world_from_cam.rotation().normalize();
  BUNDLE_RETURN_IF_ERROR(integrate(result.world_from_cam));
  last_motion_ = reference_from_cam;
  world_from_reference_ = result.world_from_cam;
  if (options_.mode == TrackingMode::kFrameToFrame) {
    reference_ = std::move(*source);
  }
  result.seconds = timer.ElapsedSeconds();
  return result;
}

}  // namespace bundle
