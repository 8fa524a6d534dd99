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
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/pipeline_config.h"
#include "apps/sequence_options.h"
#include "apps/third_party_log.h"
#include "apps/tracking_config.h"
#include "libbundle/controllers/tracking_controller.h"
#include "libbundle/io/config.h"
#include "libbundle/io/sequence.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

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

// The bad and lost frames of a run on stderr (unless --quiet).
class TrackMessages : public TrackingObserver {
 public:
  explicit TrackMessages(bool quiet) : quiet_(quiet) {}
  void OnBadFrame(int index, const std::string& why) override {
    if (!quiet_) {
      std::cerr << "bundlekit track: " << InvalidFrameLine(index, why) << "\n";
    }
  }
  void OnLostFrame(const std::string& message) override {
    if (!quiet_) std::cerr << "bundlekit track: " << message << "\n";
  }

 private:
  const bool quiet_;
};

Status RunTrack(const TrackArgs& args) {
  TrackingRunOptions options;
  BUNDLE_RETURN_IF_ERROR(LoadOptions(args, &options.tracker));
  options.max_frames = args.max_frames;
  options.num_threads = args.threads;
  options.strict = args.strict;
  options.show_progress = !args.quiet;
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(args.sequence, args.sequence_options);
  if (!reader.ok()) return reader.status();
  const NewFolders new_folders({args.out});
  BUNDLE_RETURN_IF_ERROR(CreateDirectories(args.out));
  TrackMessages messages(args.quiet);
  StatusOr<TrackingResult> result =
      TrackingController(options).Run(**reader, args.sequence, &messages);
  if (!result.ok()) {
    new_folders.Remove();
    return result.status();
  }
  const std::string trajectory = JoinPath(args.out, "trajectory.txt");
  BUNDLE_RETURN_IF_ERROR(WriteTumTrajectory(trajectory, result->estimate));
  if (result->ate && !args.quiet) {
    std::cout << "ATE RMSE " << result->ate->translation.rmse * 100.0
              << " cm over " << result->ate->translation.count << " frames\n";
  }
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(args.out, "report.json"),
                                             result->ToJson().dump(2) + "\n"));
  if (!args.quiet) {
    std::cout << "tracked " << result->num_frames - result->num_lost << "/"
              << result->num_frames << " frames, " << result->MsPerFrame()
              << " ms per frame; wrote " << trajectory << "\n";
  }
  if (!result->stopped.empty()) {
    return DataError("stopped at " + result->stopped + "; frames " +
                     std::to_string(result->num_handled) + ".." +
                     std::to_string(result->num_frames - 1) +
                     " written as invalid to " + trajectory);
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
