#include "apps/pipeline_config.h"

#include "apps/front_end_config.h"
#include "apps/tracking_config.h"
#include "libbundle/util/parallel_for.h"
#include "solvers/solver_options.h"

namespace bundle {
namespace {

Status ReadLoss(const ConfigSection& section, const std::string& name,
                RobustLoss* loss) {
  if (section.Has(name)) {
    std::string text;
    BUNDLE_RETURN_IF_ERROR(section.Get(name, &text));
    if (!ParseLossType(text, &loss->type)) {
      return InvalidArgument(section.Key(name) + " = '" + text +
                             "'; must be one of l2, huber, cauchy, tukey (" +
                             section.config()->Origin(section.Key(name)) + ")");
    }
  }
  return section.Get(name + "_scale", &loss->scale);
}

Status ReadTerms(const ConfigSection& s, BundleTermOptions* terms) {
  BUNDLE_RETURN_IF_ERROR(s.Get("sparse_weight", &terms->sparse_weight));
  BUNDLE_RETURN_IF_ERROR(s.Get("depth_weight", &terms->depth_weight));
  BUNDLE_RETURN_IF_ERROR(s.Get("color_weight", &terms->color_weight));
  BUNDLE_RETURN_IF_ERROR(ReadLoss(s, "sparse_loss", &terms->sparse_loss));
  BUNDLE_RETURN_IF_ERROR(ReadLoss(s, "depth_loss", &terms->depth_loss));
  BUNDLE_RETURN_IF_ERROR(ReadLoss(s, "color_loss", &terms->color_loss));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("dense_max_distance", &terms->dense.max_distance));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("dense_min_normal_dot", &terms->dense.min_normal_dot));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("dense_max_depth_difference", &terms->dense.max_depth_difference));
  if (s.Has("dense_color_signal")) {
    std::string text;
    BUNDLE_RETURN_IF_ERROR(s.Get("dense_color_signal", &text));
    if (!ParsePhotometricSignal(text, &terms->dense.photometric_signal)) {
      return InvalidArgument(
          s.Key("dense_color_signal") + " = '" + text +
          "'; must be one of intensity, gradient_magnitude (" +
          s.config()->Origin(s.Key("dense_color_signal")) + ")");
    }
  }
  BUNDLE_RETURN_IF_ERROR(
      s.Get("sparse_noise_aware", &terms->sparse_noise_aware));
  const ConfigSection noise = s.Section("sparse_noise");
  BUNDLE_RETURN_IF_ERROR(
      noise.Get("axial_sigma_at_1m", &terms->sparse_noise.axial_sigma_at_1m));
  BUNDLE_RETURN_IF_ERROR(noise.Get("lateral_sigma_at_1m",
                                   &terms->sparse_noise.lateral_sigma_at_1m));
  BUNDLE_RETURN_IF_ERROR(
      noise.Get("min_sigma", &terms->sparse_noise.min_sigma));
  BUNDLE_RETURN_IF_ERROR(s.Get("normalize_terms", &terms->normalize_terms));
  return s.Get("dense_pixel_stride", &terms->dense_pixel_stride);
}

Status ReadLevel(const ConfigSection& s, LevelOptions* level) {
  BUNDLE_RETURN_IF_ERROR(ReadSolverSection(s, &level->solver));
  BUNDLE_RETURN_IF_ERROR(ReadTerms(s, &level->terms));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("depth_weight_schedule", &level->depth_weight_schedule));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("color_weight_schedule", &level->color_weight_schedule));
  BUNDLE_RETURN_IF_ERROR(s.Get("dense", &level->dense));
  BUNDLE_RETURN_IF_ERROR(s.Get("color_gain", &level->color_gain));
  BUNDLE_RETURN_IF_ERROR(s.Get("max_residual", &level->max_residual));
  return s.Get("max_outlier_rounds", &level->max_outlier_rounds);
}

template <typename Enum, typename Parse>
Status ReadNamed(const ConfigSection& s, const std::string& key, Enum* value,
                 const std::string& allowed, Parse parse) {
  if (!s.Has(key)) return Status::Ok();
  std::string text;
  BUNDLE_RETURN_IF_ERROR(s.Get(key, &text));
  if (!parse(text, value)) {
    return InvalidArgument(s.Key(key) + " = '" + text + "'; must be one of " +
                           allowed + " (" + s.config()->Origin(s.Key(key)) +
                           ")");
  }
  return Status::Ok();
}

// The range of a thread-count key (parallel_for.h), with its origin.
Status CheckNumThreads(const ConfigSection& section, const std::string& key,
                       int num_threads) {
  std::string error;
  if (ValidateNumThreads(section.Key(key), num_threads, &error)) {
    return Status::Ok();
  }
  return InvalidArgument(error + " (" +
                         section.config()->Origin(section.Key(key)) + ")");
}

}  // namespace

Status ReadSolverSection(const ConfigSection& s, SolverOptions* solver) {
  const ConfigSection section = s.Section("solver");
  for (const std::string& key : SolverOptionKeys()) {
    if (!section.Has(key)) continue;
    std::string value;
    BUNDLE_RETURN_IF_ERROR(section.Get(key, &value));
    const Status status = SetSolverOption(key, value, solver);
    if (!status.ok()) {
      return InvalidArgument((s.prefix().empty() ? "" : s.prefix() + ".") +
                             status.message() + " (" +
                             s.config()->Origin(section.Key(key)) + ")");
    }
  }
  return CheckNumThreads(section, "num_threads", solver->num_threads);
}

PipelineOptions::PipelineOptions() {
  synth.num_frames = 60;
  synth.sensor = SensorOptions::Kinect();
}

bool PipelineOptions::Validate(std::string* error) const {
  if (!bundling.Validate(error) || !tsdf.Validate(error) ||
      !mesh.Validate(error)) {
    return false;
  }
  return synth.Validate(error);
}

Status ReadPipelineOptions(Config* config, PipelineOptions* options) {
  BUNDLE_RETURN_IF_ERROR(
      ReadFrontEndConfig(config, &options->bundling.front_end));
  BundlingOptions& b = options->bundling;
  const ConfigSection bundling = config->Section("bundling");
  BUNDLE_RETURN_IF_ERROR(bundling.Get("chunk_size", &b.chunk_size));
  BUNDLE_RETURN_IF_ERROR(bundling.Get("chunk_overlap", &b.chunk_overlap));
  BUNDLE_RETURN_IF_ERROR(
      bundling.Get("keyframe_max_features", &b.keyframe_max_features));
  BUNDLE_RETURN_IF_ERROR(
      bundling.Get("min_frame_keypoints", &b.min_frame_keypoints));
  BUNDLE_RETURN_IF_ERROR(bundling.Get("min_frame_valid_depth_fraction",
                                      &b.min_frame_valid_depth_fraction));
  BUNDLE_RETURN_IF_ERROR(bundling.Get("verify_max_error", &b.verify_max_error));
  BUNDLE_RETURN_IF_ERROR(
      bundling.Get("verify_min_valid_fraction", &b.verify_min_valid_fraction));
  BUNDLE_RETURN_IF_ERROR(bundling.Get("num_threads", &b.num_threads));
  BUNDLE_RETURN_IF_ERROR(
      CheckNumThreads(bundling, "num_threads", b.num_threads));
  BUNDLE_RETURN_IF_ERROR(
      bundling.Get("global_max_candidates", &b.global_max_candidates));
  BUNDLE_RETURN_IF_ERROR(bundling.Get("icp_fallback", &b.icp_fallback));
  BUNDLE_RETURN_IF_ERROR(
      bundling.Get("icp_correspondences", &b.icp_correspondences));
  BUNDLE_RETURN_IF_ERROR(bundling.Get("icp_verify", &b.icp_verify));
  BUNDLE_RETURN_IF_ERROR(ReadIcpConfig(bundling.Section("icp"), &b.icp));
  BUNDLE_RETURN_IF_ERROR(bundling.Get("icp_verify_max_translation",
                                      &b.icp_verify_max_translation));
  BUNDLE_RETURN_IF_ERROR(bundling.Get("icp_verify_max_rotation_deg",
                                      &b.icp_verify_max_rotation_deg));
  BUNDLE_RETURN_IF_ERROR(ReadLevel(config->Section("local"), &b.local));
  BUNDLE_RETURN_IF_ERROR(ReadLevel(config->Section("global"), &b.global));
  const ConfigSection refine = config->Section("refine");
  BUNDLE_RETURN_IF_ERROR(refine.Get("enabled", &b.refine.enabled));
  BUNDLE_RETURN_IF_ERROR(ReadSolverSection(refine, &b.refine.solver));
  BUNDLE_RETURN_IF_ERROR(ReadTerms(refine, &b.refine.terms));
  BUNDLE_RETURN_IF_ERROR(refine.Get("color_gain", &b.refine.color_gain));
  BUNDLE_RETURN_IF_ERROR(
      refine.Get("max_neighbor_offset", &b.refine.max_neighbor_offset));
  BUNDLE_RETURN_IF_ERROR(
      refine.Get("dense_chunk_pairs", &b.refine.dense_chunk_pairs));
  BUNDLE_RETURN_IF_ERROR(
      refine.Get("max_view_angle_deg", &b.refine.max_view_angle_deg));
  BUNDLE_RETURN_IF_ERROR(
      refine.Get("min_valid_fraction", &b.refine.min_valid_fraction));
  BUNDLE_RETURN_IF_ERROR(
      refine.Get("max_pose_change", &b.refine.max_pose_change));
  BUNDLE_RETURN_IF_ERROR(
      refine.Get("dense_level_widths", &b.refine.dense_level_widths));
  BUNDLE_RETURN_IF_ERROR(
      refine.Get("dense_level_strides", &b.refine.dense_level_strides));

  const ConfigSection tsdf = config->Section("tsdf");
  TsdfOptions& t = options->tsdf;
  BUNDLE_RETURN_IF_ERROR(tsdf.Get("voxel_size", &t.voxel_size));
  BUNDLE_RETURN_IF_ERROR(tsdf.Get("truncation", &t.truncation));
  BUNDLE_RETURN_IF_ERROR(
      tsdf.Get("truncation_per_metre", &t.truncation_per_metre));
  BUNDLE_RETURN_IF_ERROR(tsdf.Get("min_depth", &t.min_depth));
  BUNDLE_RETURN_IF_ERROR(tsdf.Get("max_depth", &t.max_depth));
  BUNDLE_RETURN_IF_ERROR(
      ReadNamed(tsdf, "weighting", &t.weighting,
                "constant, inverse_square_depth, bundlefusion",
                [](const std::string& s, TsdfWeighting* w) {
                  return TsdfWeightingFromString(s, w);
                }));
  BUNDLE_RETURN_IF_ERROR(tsdf.Get("max_weight", &t.max_weight));
  BUNDLE_RETURN_IF_ERROR(tsdf.Get("max_memory_mb", &t.max_memory_mb));
  const ConfigSection mesh = config->Section("mesh");
  BUNDLE_RETURN_IF_ERROR(mesh.Get("min_weight", &options->mesh.min_weight));
  BUNDLE_RETURN_IF_ERROR(mesh.Get("write", &options->write_mesh));

  const ConfigSection synth = config->Section("synth");
  SyntheticSequenceOptions& sy = options->synth;
  BUNDLE_RETURN_IF_ERROR(synth.Get("num_frames", &sy.num_frames));
  int64_t synth_seed = static_cast<int64_t>(sy.seed);
  BUNDLE_RETURN_IF_ERROR(synth.Get("seed", &synth_seed));
  sy.seed = static_cast<uint64_t>(synth_seed);
  BUNDLE_RETURN_IF_ERROR(synth.Get("fps", &sy.fps));
  if (synth.Has("scene")) {
    std::string name;
    BUNDLE_RETURN_IF_ERROR(synth.Get("scene", &name));
    StatusOr<ScenePreset> scene = ParseScenePreset(name);
    if (!scene.ok()) {
      return InvalidArgument("synth.scene: " + scene.status().message());
    }
    sy.scene = *scene;
  }
  if (synth.Has("trajectory")) {
    std::string name;
    BUNDLE_RETURN_IF_ERROR(synth.Get("trajectory", &name));
    StatusOr<TrajectoryPreset> preset = ParseTrajectoryPreset(name);
    if (!preset.ok()) {
      return InvalidArgument("synth.trajectory: " + preset.status().message());
    }
    sy.trajectory.preset = *preset;
  }
  if (synth.Has("sensor")) {
    std::string name;
    BUNDLE_RETURN_IF_ERROR(synth.Get("sensor", &name));
    if (name == "kinect") {
      sy.sensor = SensorOptions::Kinect();
    } else if (name == "none") {
      sy.sensor = SensorOptions::None();
    } else {
      return InvalidArgument("synth.sensor = '" + name +
                             "'; must be one of kinect, none");
    }
  }
  return Status::Ok();
}

Status ReadWholeConfig(Config* config, PipelineOptions* pipeline,
                       TrackerOptions* tracking) {
  TrackerOptions scratch;
  TrackerOptions* track = tracking != nullptr ? tracking : &scratch;
  BUNDLE_RETURN_IF_ERROR(ReadPipelineOptions(config, pipeline));
  BUNDLE_RETURN_IF_ERROR(ReadTrackingConfig(config, track));
  BUNDLE_RETURN_IF_ERROR(config->CheckAllConsumed());
  BUNDLE_RETURN_IF_ERROR(ValidateOptions(*pipeline));
  track->tsdf = pipeline->tsdf;
  return ValidateOptions(*track);
}

}  // namespace bundle
