// bundlekit synth: renders a synthetic RGB-D sequence with exact ground truth
// into a TUM-layout folder (libbundle/synth/synth_writer.h).
#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.h"
#include "libbundle/io/camera_presets.h"
#include "libbundle/synth/synth_writer.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/timer.h"

namespace bundle {
namespace {

struct SynthArgs {
  std::string out;
  std::string scene = "room";
  std::string trajectory = "loop";
  int frames = 90;
  uint64_t seed = 0;
  std::string noise = "kinect";
  std::string camera = "primesense_default";
  int motion_blur = 1;
  std::string speed = "fast";
  double depth_offset_s = SyntheticSequenceOptions().depth_time_offset_s;
  double depth_stamp_offset_s = 0.0;
  bool no_mesh = false;
  int threads = 0;
  bool quiet = false;
};

Status RunSynth(const SynthArgs& args) {
  SyntheticSequenceOptions options;
  StatusOr<ScenePreset> scene = ParseScenePreset(args.scene);
  if (!scene.ok()) return scene.status();
  options.scene = *scene;
  StatusOr<TrajectoryPreset> trajectory =
      ParseTrajectoryPreset(args.trajectory);
  if (!trajectory.ok()) return trajectory.status();
  options.trajectory.preset = *trajectory;
  StatusOr<SensorOptions> sensor = SensorOptionsFromName(args.noise);
  if (!sensor.ok()) return sensor.status();
  options.sensor = *sensor;
  options.sensor.motion_blur_samples = args.motion_blur;
  StatusOr<CameraIntrinsics> camera = LoadCamera(args.camera);
  if (!camera.ok()) {
    return InvalidArgument("--camera: " + camera.status().message());
  }
  options.camera = *camera;
  if (args.speed == "handheld") {
    options.max_speed_m_s = 0.5;
    options.max_rate_deg_s = 60.0;
  } else if (args.speed != "fast") {
    return InvalidArgument("--speed = '" + args.speed +
                           "'; must be one of fast, handheld");
  }
  options.num_frames = args.frames;
  options.depth_time_offset_s = args.depth_offset_s;
  options.depth_stamp_offset_s = args.depth_stamp_offset_s;
  options.seed = args.seed;
  options.num_threads = args.threads;

  StatusOr<std::unique_ptr<SyntheticSequence>> sequence =
      SyntheticSequence::Create(options);
  if (!sequence.ok()) return sequence.status();
  SynthWriteOptions write;
  write.show_progress = !args.quiet;
  write.write_mesh = !args.no_mesh;
  write.num_threads = args.threads;
  Timer timer;
  const NewFolders folders(
      {args.out, JoinPath(args.out, "rgb"), JoinPath(args.out, "depth")});
  const Status written = WriteSyntheticSequence(**sequence, args.out, write);
  if (!written.ok()) {
    folders.Remove();
    return written;
  }
  if (!args.quiet) {
    std::cout << "bundlekit synth: wrote " << options.num_frames
              << " frames of " << args.scene << "/" << args.trajectory
              << " (seed " << args.seed << ", noise " << args.noise << ") to "
              << args.out << " in " << timer.ElapsedSeconds() << " s; peak "
              << (*sequence)->speed().peak_m_s << " m/s, "
              << (*sequence)->speed().peak_deg_s << " deg/s (mean "
              << (*sequence)->speed().mean_m_s << " m/s, "
              << (*sequence)->speed().mean_deg_s << " deg/s)\n";
  }
  return Status::Ok();
}

}  // namespace

void AddSynthCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand(
      "synth",
      "Render a synthetic RGB-D sequence with exact ground truth (TUM layout, "
      "gt_mesh.ply, scene.json)");
  auto args = std::make_shared<SynthArgs>();
  sub->add_option("--out", args->out, "Output folder")
      ->check(OutputFolder())
      ->required();
  sub->add_option("--scene", args->scene, "room | desk | corridor | half_plain")
      ->capture_default_str();
  sub->add_option("--trajectory", args->trajectory, "loop | sweep | fast")
      ->capture_default_str();
  sub->add_option("--frames", args->frames, "Number of frames (30 Hz)")
      ->capture_default_str();
  sub->add_option("--seed", args->seed,
                  "Seed of textures, shake and noise; same seed, same bytes")
      ->capture_default_str();
  sub->add_option("--noise", args->noise,
                  "none (exact depth and colour) | kinect (Kinect v1 model)")
      ->capture_default_str();
  sub->add_option("--camera", args->camera,
                  "Camera preset or YAML; its distortion (e.g. tum_fr1) is "
                  "applied to the colour images")
      ->check(ReadableCameraFile())
      ->capture_default_str();
  sub->add_option("--speed", args->speed,
                  "fast (the presets' own motion, a robustness case) | "
                  "handheld (base motion slowed to <= 0.5 m/s and <= 60 "
                  "deg/s peak, as TUM fr1)")
      ->capture_default_str();
  sub->add_option("--motion-blur", args->motion_blur,
                  "Colour sub-frame samples (1 = no motion blur)")
      ->capture_default_str();
  sub->add_option("--depth-offset", args->depth_offset_s,
                  "Seconds the depth is taken after the colour (the truth; "
                  "synth.depth_time_offset_s)")
      ->capture_default_str();
  sub->add_option("--depth-stamp-offset", args->depth_stamp_offset_s,
                  "Seconds added to the written depth stamps (a depth clock "
                  "off by a constant; synth.depth_stamp_offset_s)")
      ->capture_default_str();
  sub->add_flag("--no-mesh", args->no_mesh, "Skip gt_mesh.ply");
  AddThreadsOption(sub, &args->threads, "Threads (0 = all)");
  sub->add_flag("--quiet", args->quiet, "No progress or summary");
  sub->callback([args, exit_code] {
    *exit_code = ReportStatus("synth", RunSynth(*args));
  });
}

}  // namespace bundle
