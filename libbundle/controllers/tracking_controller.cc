#include "libbundle/controllers/tracking_controller.h"

#include <algorithm>
#include <memory>
#include <optional>
#include <utility>

#include "libbundle/frames/frame.h"
#include "libbundle/util/progress.h"
#include "libbundle/util/timer.h"

namespace bundle {
namespace {

// The tracker halves the images downsample_levels + icp.num_levels - 1
// times.
Status CheckImageSize(const CameraIntrinsics& camera,
                      const TrackerOptions& options) {
  const int halving =
      1 << (options.downsample_levels + options.icp.num_levels - 1);
  if (camera.width % halving == 0 && camera.height % halving == 0) {
    return Status::Ok();
  }
  return InvalidArgument(
      "image size " + std::to_string(camera.width) + "x" +
      std::to_string(camera.height) + " does not halve into " +
      "tracking.downsample_levels = " +
      std::to_string(options.downsample_levels) +
      " + tracking.icp.num_levels = " + std::to_string(options.icp.num_levels) +
      " levels");
}

// Undistortion and range gating only; the tracker filters its own copy.
FrameOptions PreprocessOptions(const TrackerOptions& options,
                               const CameraIntrinsics& camera,
                               int num_threads) {
  FrameOptions frame_options;
  frame_options.depth.min_depth = options.depth.min_depth;
  frame_options.depth.max_depth = options.depth.max_depth;
  frame_options.depth.bilateral = false;
  frame_options.depth.erosion_radius = 0;
  frame_options.pyramid_levels = 1;
  // The tracker does not use the dense cache; it only has to fit the images.
  frame_options.dense.width = std::min(frame_options.dense.width, camera.width);
  frame_options.dense.height =
      std::min(frame_options.dense.height, camera.height);
  frame_options.num_threads = num_threads;
  return frame_options;
}

// Frame `index` read and preprocessed, or why it could not be.
StatusOr<std::pair<RgbdFrame, FrameImages>> ReadImages(
    const SequenceReader& reader, int index, const FrameOptions& options) {
  StatusOr<RgbdFrame> frame = reader.ReadFrame(index);
  if (!frame.ok()) return frame.status();
  StatusOr<FrameImages> images = PreprocessFrame(frame->color, frame->depth,
                                                 reader.info().camera, options);
  if (!images.ok()) {
    return DataError("frame " + std::to_string(index) + ": " +
                     images.status().message());
  }
  return std::make_pair(std::move(*frame), std::move(*images));
}

void AddInvalidPose(double timestamp, TrackingResult* result) {
  StampedPose pose;
  pose.timestamp = timestamp;
  pose.valid = false;
  result->estimate.push_back(pose);
  ++result->num_lost;
}

void AddBadFrame(int index, double timestamp, const std::string& why,
                 TrackingResult* result) {
  AddInvalidPose(timestamp, result);
  result->invalid.push_back({{"frame", index}, {"reason", why}});
  result->per_frame.push_back({{"index", index},
                               {"timestamp", timestamp},
                               {"valid", false},
                               {"message", why}});
}

void AddTrackedFrame(int index, const FrameInfo& info,
                     const TrackedFrame& tracked, TrackingResult* result) {
  result->tracking_s += tracked.seconds;
  ++result->num_tracked;
  StampedPose pose;
  pose.timestamp = info.timestamp;
  pose.valid = tracked.valid;
  pose.world_from_cam =
      tracked.valid ? tracked.world_from_cam : Pose3d::Identity();
  result->estimate.push_back(pose);
  if (info.world_from_cam_gt) {
    result->ground_truth.push_back(
        {info.timestamp, *info.world_from_cam_gt, true});
  }
  if (!tracked.valid) ++result->num_lost;
  nlohmann::json f;
  f["index"] = index;
  f["timestamp"] = info.timestamp;
  f["valid"] = tracked.valid;
  f["iterations"] = tracked.icp.total_iterations;
  f["inliers"] = tracked.icp.num_inliers;
  f["rms_m"] = tracked.icp.final_rms;
  f["termination"] = tracked.first
                         ? "first_frame"
                         : IcpTerminationName(tracked.icp.termination);
  f["seconds"] = tracked.seconds;
  f["icp_seconds"] = tracked.icp_seconds;
  f["raycast_seconds"] = tracked.raycast_seconds;
  f["integrate_seconds"] = tracked.integrate_seconds;
  if (!tracked.message.empty()) f["message"] = tracked.message;
  result->per_frame.push_back(f);
}

void Evaluate(TrackingResult* result) {
  if (result->ground_truth.empty()) return;
  StatusOr<AteResult> ate = ComputeAte(result->ground_truth, result->estimate);
  if (ate.ok()) {
    result->ate = std::move(*ate);
  } else {
    result->ate_error = ate.status().message();
  }
}

}  // namespace

std::string TrackingMethodName(const TrackerOptions& options) {
  if (options.mode == TrackingMode::kFrameToFrame) return "icp";
  return options.icp.color_weight > 0 ? "rgbd" : "icp-model";
}

nlohmann::json TrackingResult::ToJson() const {
  nlohmann::json report;
  report["sequence"] = sequence_name;
  report["format"] = format;
  report["camera"] = camera;
  report["method"] = TrackingMethodName(options);
  report["mode"] = TrackingModeName(options.mode);
  report["metric"] = IcpMetricName(options.icp.metric);
  report["color_weight"] = options.icp.color_weight;
  report["sampling"] = IcpSamplingName(options.icp.sampling);
  report["association"] = IcpAssociationName(options.icp.association);
  report["tracking_size"] = {tracking_width, tracking_height};
  report["frames"] = num_frames;
  report["tracked_frames"] = num_tracked;
  report["lost_frames"] = num_lost;
  if (!stopped.empty()) report["stopped"] = stopped;
  report["ms_per_frame"] = MsPerFrame();
  report["per_frame"] = per_frame;
  report["invalid"] = invalid;
  if (ate) {
    report["ate"] = {{"rmse", ate->translation.rmse},
                     {"mean", ate->translation.mean},
                     {"median", ate->translation.median},
                     {"max", ate->translation.max},
                     {"count", ate->translation.count}};
  } else if (!ate_error.empty()) {
    report["ate_error"] = ate_error;
  }
  report["total_seconds"] = total_s;
  return report;
}

TrackingController::TrackingController(const TrackingRunOptions& options)
    : options_(options) {}

StatusOr<TrackingResult> TrackingController::Run(
    const SequenceReader& reader, const std::string& sequence_name,
    TrackingObserver* observer) const {
  Timer total;
  TrackingObserver quiet;
  if (observer == nullptr) observer = &quiet;
  const TrackerOptions& options = options_.tracker;
  TrackingResult result;
  result.num_frames = options_.max_frames > 0
                          ? std::min(options_.max_frames, reader.NumFrames())
                          : reader.NumFrames();
  if (result.num_frames == 0) {
    return DataError("sequence '" + sequence_name + "' has no frames");
  }
  const CameraIntrinsics& camera = reader.info().camera;
  BUNDLE_RETURN_IF_ERROR(CheckImageSize(camera, options));
  result.sequence_name = sequence_name;
  result.format = reader.info().format;
  result.camera = camera.name;
  result.options = options;
  result.tracking_width = camera.width >> options.downsample_levels;
  result.tracking_height = camera.height >> options.downsample_levels;
  const FrameOptions frame_options =
      PreprocessOptions(options, camera, options_.num_threads);

  std::unique_ptr<Tracker> tracker;
  Progress progress("track", result.num_frames, options_.show_progress);
  for (int i = 0; i < result.num_frames; ++i) {
    result.num_handled = i + 1;
    StatusOr<std::pair<RgbdFrame, FrameImages>> read =
        ReadImages(reader, i, frame_options);
    if (!read.ok()) {
      const Status& bad = read.status();
      if (bad.code() == StatusCode::kCancelled) return bad;
      if (options_.strict) {
        return Status(bad.code(),
                      bad.message() +
                          " (--strict stops at the first bad frame; nothing "
                          "was written)");
      }
      observer->OnBadFrame(i, bad.message());
      AddBadFrame(i, reader.Frame(i).timestamp, bad.message(), &result);
      progress.Advance();
      continue;
    }
    const auto& [frame, images] = *read;
    if (tracker == nullptr) {
      tracker = std::make_unique<Tracker>(options, images.camera);
    }
    StatusOr<TrackedFrame> tracked = tracker->Track(images.depth, images.color);
    if (!tracked.ok()) {
      return DataError("frame " + std::to_string(i) + ": " +
                       tracked.status().message());
    }
    AddTrackedFrame(i, frame.info, *tracked, &result);
    if (!tracked->valid) observer->OnLostFrame(tracked->message);
    progress.Advance();
    if (tracked->stop) {
      result.stopped = tracked->message;
      break;
    }
  }
  progress.Finish();
  if (result.num_tracked == 0) {
    return DataError("no frame could be tracked (" +
                     std::to_string(result.num_frames) +
                     " bad frames; frame 0: " +
                     result.invalid[0]["reason"].get<std::string>() +
                     "); nothing was written");
  }
  // The frames after a stop: invalid lines, so the file has one per frame.
  for (int i = result.num_handled; i < result.num_frames; ++i) {
    AddInvalidPose(reader.Frame(i).timestamp, &result);
  }
  Evaluate(&result);
  result.total_s = total.ElapsedSeconds();
  return result;
}

}  // namespace bundle
