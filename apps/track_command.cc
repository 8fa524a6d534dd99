// bundlekit track: dense ICP tracking of a sequence, the KinectFusion
// baseline (libbundle/tracking).
//
//   bundlekit track SEQUENCE --out DIR [--config FILE] [--set key=value]...
//                   [--method icp|icp-model|rgbd] [--downsample N]
//                   [--voxel-size M]
//
// Every option is a key of the tracking: section of configs/default.yaml
// (apps/tracking_config.h); the tracker's TSDF is the tsdf: section. The
// whole config is read and checked like reconstruct's, so an unknown or
// invalid key exits 2 naming it before any frame is read. The flags are
// shortcuts applied before the --set assignments:
//   --method icp        tracking.mode=frame_to_frame, icp.color_weight=0;
//   --method icp-model  tracking.mode=frame_to_model, icp.color_weight=0
//                       (KinectFusion: ICP against the TSDF ray-cast at the
//                       previous pose, each frame integrated at its pose);
//   --method rgbd       frame_to_model with the photometric term
//                       (tracking.icp.color_weight=0.01 m per unit intensity);
//   --downsample N      tracking.downsample_levels=N;
//   --voxel-size M      tsdf.voxel_size=M.
// Writes DIR/trajectory.txt (TUM; lost frames as "# <timestamp> invalid")
// and DIR/report.json (per frame: iterations, inliers, RMS, times, why a
// frame was lost; ATE when the sequence has ground truth). A lost frame is
// reported on stderr and tracking goes on from the last good pose; after
// tracking.max_consecutive_lost lost frames in a row the run stops, writes
// both files (the frames not tracked marked invalid) and exits 1.
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/pipeline_config.h"
#include "apps/sequence_options.h"
#include "apps/third_party_log.h"
#include "apps/tracking_config.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/frames/frame.h"
#include "libbundle/io/config.h"
#include "libbundle/io/sequence.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/tracking/tracker.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/progress.h"
#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"

namespace bundle {
namespace {

struct TrackArgs {
  std::string sequence;
  std::string out;
  std::string config;
  std::vector<std::string> sets;
  std::string method;  // empty: as the config says
  int max_frames = 0;
  int downsample = -1;      // < 0: as the config says
  double voxel_size = 0.0;  // <= 0: as the config says
  int threads = 0;
  bool quiet = false;
  bool strict = false;  // a bad frame stops the run (default: skip it)
  SequenceOptions sequence_options;
};

// The --set assignments the shortcut flags stand for, in front of the
// user's own.
StatusOr<std::vector<std::string>> Assignments(const TrackArgs& args) {
  std::vector<std::string> sets;
  if (!args.method.empty()) {
    if (args.method == "icp") {
      sets = {"tracking.mode=frame_to_frame", "tracking.icp.color_weight=0"};
    } else if (args.method == "icp-model") {
      sets = {"tracking.mode=frame_to_model", "tracking.icp.color_weight=0"};
    } else if (args.method == "rgbd") {
      sets = {"tracking.mode=frame_to_model", "tracking.icp.color_weight=0.01"};
    } else {
      return InvalidArgument("--method = '" + args.method +
                             "'; must be one of icp, icp-model, rgbd");
    }
  }
  if (args.downsample >= 0) {
    sets.push_back("tracking.downsample_levels=" +
                   std::to_string(args.downsample));
  }
  if (args.voxel_size > 0) {
    sets.push_back("tsdf.voxel_size=" + FormatDouble(args.voxel_size));
  }
  sets.insert(sets.end(), args.sets.begin(), args.sets.end());
  return sets;
}

// Options from the config layers, the shortcuts and --set, checked before
// any work. Every section of the file is read (the front end and bundler
// ones too) so that a config shared with reconstruct is checked whole.
Status LoadOptions(const TrackArgs& args, TrackerOptions* options) {
  StatusOr<std::vector<std::string>> sets = Assignments(args);
  if (!sets.ok()) return sets.status();
  StatusOr<CommandConfig> config = LoadCommandConfig(args.config, *sets);
  if (!config.ok()) return config.status();
  *options = config->tracking;
  options->icp.num_threads = args.threads;
  options->tsdf.num_threads = args.threads;
  options->raycast.num_threads = args.threads;
  return ValidateOptions(*options);
}

// The --method a set of options amounts to.
std::string MethodName(const TrackerOptions& options) {
  if (options.mode == TrackingMode::kFrameToFrame) return "icp";
  return options.icp.color_weight > 0 ? "rgbd" : "icp-model";
}

Status RunTrack(const TrackArgs& args) {
  Timer total;
  TrackerOptions options;
  BUNDLE_RETURN_IF_ERROR(LoadOptions(args, &options));
  StatusOr<std::unique_ptr<SequenceReader>> opened =
      OpenSequence(args.sequence, args.sequence_options);
  if (!opened.ok()) return opened.status();
  const SequenceReader& reader = **opened;
  const int num_frames = args.max_frames > 0
                             ? std::min(args.max_frames, reader.NumFrames())
                             : reader.NumFrames();
  if (num_frames == 0) {
    return DataError("sequence '" + args.sequence + "' has no frames");
  }
  const CameraIntrinsics& camera = reader.info().camera;
  const int halving =
      1 << (options.downsample_levels + options.icp.num_levels - 1);
  if (camera.width % halving != 0 || camera.height % halving != 0) {
    return InvalidArgument("image size " + std::to_string(camera.width) + "x" +
                           std::to_string(camera.height) +
                           " does not halve into " +
                           "tracking.downsample_levels = " +
                           std::to_string(options.downsample_levels) +
                           " + tracking.icp.num_levels = " +
                           std::to_string(options.icp.num_levels) + " levels");
  }
  BUNDLE_RETURN_IF_ERROR(CreateDirectories(args.out));

  // Undistortion and range gating only; the tracker filters its own copy.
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
  frame_options.num_threads = args.threads;

  std::unique_ptr<Tracker> tracker;
  Trajectory estimate;
  Trajectory ground_truth;
  nlohmann::json frames = nlohmann::json::array();
  int num_lost = 0;
  int num_tracked = 0;  // frames Track() saw
  std::string stopped;  // why the run stopped early
  double tracking_seconds = 0;
  // Bad frames (unreadable or unusable images): skipped, reported on stderr
  // and in report.json, an invalid line in trajectory.txt; --strict stops.
  nlohmann::json invalid = nlohmann::json::array();
  int next = 0;  // the first frame not handled yet
  Progress progress("track", num_frames, !args.quiet);
  for (int i = 0; i < num_frames; ++i) {
    next = i + 1;
    StatusOr<RgbdFrame> frame = reader.ReadFrame(i);
    Status bad = frame.status();
    std::optional<FrameImages> images;
    if (bad.ok()) {
      StatusOr<FrameImages> pre =
          PreprocessFrame(frame->color, frame->depth, camera, frame_options);
      if (pre.ok()) {
        images = std::move(*pre);
      } else {
        bad = DataError("frame " + std::to_string(i) + ": " +
                        pre.status().message());
      }
    }
    if (!bad.ok()) {
      if (bad.code() == StatusCode::kCancelled) return bad;
      if (args.strict) {
        return Status(bad.code(),
                      bad.message() +
                          " (--strict stops at the first bad frame; nothing "
                          "was written)");
      }
      if (!args.quiet) {
        std::cerr << "bundlekit track: " << InvalidFrameLine(i, bad.message())
                  << "\n";
      }
      StampedPose pose;
      pose.timestamp = reader.Frame(i).timestamp;
      pose.valid = false;
      estimate.push_back(pose);
      ++num_lost;
      invalid.push_back({{"frame", i}, {"reason", bad.message()}});
      frames.push_back({{"index", i},
                        {"timestamp", pose.timestamp},
                        {"valid", false},
                        {"message", bad.message()}});
      progress.Advance();
      continue;
    }
    if (tracker == nullptr) {
      tracker = std::make_unique<Tracker>(options, images->camera);
    }
    StatusOr<TrackedFrame> tracked =
        tracker->Track(images->depth, images->color);
    if (!tracked.ok()) {
      return DataError("frame " + std::to_string(i) + ": " +
                       tracked.status().message());
    }
    tracking_seconds += tracked->seconds;
    ++num_tracked;
    StampedPose pose;
    pose.timestamp = frame->info.timestamp;
    pose.valid = tracked->valid;
    pose.world_from_cam =
        tracked->valid ? tracked->world_from_cam : Pose3d::Identity();
    estimate.push_back(pose);
    if (frame->info.world_from_cam_gt) {
      ground_truth.push_back(
          {frame->info.timestamp, *frame->info.world_from_cam_gt, true});
    }
    if (!tracked->valid) {
      ++num_lost;
      if (!args.quiet)
        std::cerr << "bundlekit track: " << tracked->message << "\n";
    }
    nlohmann::json f;
    f["index"] = i;
    f["timestamp"] = frame->info.timestamp;
    f["valid"] = tracked->valid;
    f["iterations"] = tracked->icp.total_iterations;
    f["inliers"] = tracked->icp.num_inliers;
    f["rms_m"] = tracked->icp.final_rms;
    f["termination"] = tracked->first
                           ? "first_frame"
                           : IcpTerminationName(tracked->icp.termination);
    f["seconds"] = tracked->seconds;
    f["icp_seconds"] = tracked->icp_seconds;
    f["raycast_seconds"] = tracked->raycast_seconds;
    f["integrate_seconds"] = tracked->integrate_seconds;
    if (!tracked->message.empty()) f["message"] = tracked->message;
    frames.push_back(f);
    progress.Advance();
    if (tracked->stop) {
      stopped = tracked->message;
      break;
    }
  }
  progress.Finish();
  if (num_tracked == 0) {
    return DataError(
        "no frame could be tracked (" + std::to_string(num_frames) +
        " bad frames; frame 0: " + invalid[0]["reason"].get<std::string>() +
        "); nothing was written");
  }
  // The frames after a stop: invalid lines, so the file has one per frame.
  for (int i = next; i < num_frames; ++i) {
    StampedPose pose;
    pose.timestamp = reader.Frame(i).timestamp;
    pose.valid = false;
    estimate.push_back(pose);
    ++num_lost;
  }
  BUNDLE_RETURN_IF_ERROR(
      WriteTumTrajectory(JoinPath(args.out, "trajectory.txt"), estimate));

  nlohmann::json report;
  report["sequence"] = args.sequence;
  report["format"] = reader.info().format;
  report["camera"] = camera.name;
  report["method"] = MethodName(options);
  report["mode"] = TrackingModeName(options.mode);
  report["metric"] = IcpMetricName(options.icp.metric);
  report["color_weight"] = options.icp.color_weight;
  report["sampling"] = IcpSamplingName(options.icp.sampling);
  report["association"] = IcpAssociationName(options.icp.association);
  report["tracking_size"] = {camera.width >> options.downsample_levels,
                             camera.height >> options.downsample_levels};
  report["frames"] = num_frames;
  report["tracked_frames"] = num_tracked;
  report["lost_frames"] = num_lost;
  if (!stopped.empty()) report["stopped"] = stopped;
  report["ms_per_frame"] = 1000.0 * tracking_seconds / num_tracked;
  report["per_frame"] = frames;
  report["invalid"] = invalid;
  if (!ground_truth.empty()) {
    StatusOr<AteResult> ate = ComputeAte(ground_truth, estimate);
    if (ate.ok()) {
      report["ate"] = {{"rmse", ate->translation.rmse},
                       {"mean", ate->translation.mean},
                       {"median", ate->translation.median},
                       {"max", ate->translation.max},
                       {"count", ate->translation.count}};
      if (!args.quiet) {
        std::cout << "ATE RMSE " << ate->translation.rmse * 100.0 << " cm over "
                  << ate->translation.count << " frames\n";
      }
    } else {
      report["ate_error"] = ate.status().message();
    }
  }
  report["total_seconds"] = total.ElapsedSeconds();
  const std::string text = report.dump(2) + "\n";
  BUNDLE_RETURN_IF_ERROR(
      WriteFileAtomically(JoinPath(args.out, "report.json"), text));
  if (!args.quiet) {
    std::cout << "tracked " << num_frames - num_lost << "/" << num_frames
              << " frames, " << 1000.0 * tracking_seconds / num_tracked
              << " ms per frame; wrote " << JoinPath(args.out, "trajectory.txt")
              << "\n";
  }
  if (!stopped.empty()) {
    return DataError(
        "stopped at " + stopped + "; frames " + std::to_string(next) + ".." +
        std::to_string(num_frames - 1) + " written as invalid to " +
        JoinPath(args.out, "trajectory.txt"));
  }
  return Status::Ok();
}

}  // namespace

void AddTrackCommand(CLI::App* app, int* exit_code) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* command = app->add_subcommand(
      "track", "Dense ICP tracking (KinectFusion baseline) of a sequence");
  command->add_option("sequence", args->sequence, "Sequence folder or file")
      ->required();
  command->add_option("--out", args->out, "Output folder")
      ->check(OutputFolder())
      ->required();
  command
      ->add_option("--config", args->config,
                   "YAML config (default: the embedded "
                   "configs/default.yaml); its tracking: section")
      ->check(ReadableFile());
  command->add_option("--set", args->sets,
                      "Override a config key, e.g. "
                      "--set tracking.icp.metric=symmetric (repeatable)");
  command->add_option("--method", args->method,
                      "Shortcut: icp (tracking.mode=frame_to_frame), "
                      "icp-model (frame_to_model), rgbd (frame_to_model + "
                      "tracking.icp.color_weight=0.01); default: the config");
  AddFrameCountOption(command, "--max-frames", &args->max_frames,
                      "Track only the first N frames (0 = all)");
  command
      ->add_option("--downsample", args->downsample,
                   "Shortcut for tracking.downsample_levels: track on the "
                   "images halved this many times (the TSDF still "
                   "integrates full images)")
      ->check(CLI::NonNegativeNumber);
  command
      ->add_option("--voxel-size", args->voxel_size,
                   "Shortcut for tsdf.voxel_size, metres")
      ->check(CLI::PositiveNumber);
  AddThreadsOption(command, &args->threads, "Threads (0 = all)");
  command->add_flag("--quiet", args->quiet, "No progress or summary");
  command->add_flag("--strict", args->strict,
                    "Stop at the first bad frame (unreadable or unusable "
                    "images) instead of skipping and reporting it");
  AddSequenceOptions(command, &args->sequence_options);
  AddVerboseFlag(command);
  command->callback([args, exit_code]() {
    *exit_code = ReportStatus("track", RunTrack(*args));
  });
}

}  // namespace bundle
