#include "libbundle/synth/synth_writer.h"

#include <vector>

#include <nlohmann/json.hpp>

#include "libbundle/io/camera_presets.h"
#include "libbundle/io/image_io.h"
#include "libbundle/io/ply.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/progress.h"

namespace bundle {
namespace {

using nlohmann::ordered_json;

ordered_json Vec(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string ListHeader(const SyntheticSequence& sequence,
                       const std::string& what) {
  const SyntheticSequenceOptions& o = sequence.options();
  std::string camera = o.camera.name;
  // The TUM reader recognises the freiburg presets by this word.
  if (camera.rfind("tum_fr", 0) == 0 && camera.size() == 7) {
    camera += ", freiburg" + camera.substr(6) + " calibration";
  }
  return "# " + what + "\n# file: 'bundlekit synth " +
         ScenePresetName(o.scene) + " " +
         TrajectoryPresetName(o.trajectory.preset) + " seed " +
         std::to_string(o.seed) + " (camera " + camera +
         ")'\n# timestamp filename\n";
}

}  // namespace

std::string SceneDescriptionJson(const SyntheticSequence& sequence) {
  const SyntheticSequenceOptions& o = sequence.options();
  const SensorOptions& s = o.sensor;
  ordered_json j;
  j["generator"] = "bundlekit synth";
  j["scene"] = ScenePresetName(o.scene);
  j["trajectory"] = {{"preset", TrajectoryPresetName(o.trajectory.preset)},
                     {"duration_s", sequence.trajectory().options().duration_s},
                     {"shake_translation_m", o.trajectory.shake_translation_m},
                     {"shake_rotation_deg", o.trajectory.shake_rotation_deg},
                     {"fast_peak_rate_deg_s",
                      sequence.trajectory().options().fast_peak_rate_deg_s},
                     {"max_speed_m_s", o.max_speed_m_s},
                     {"max_rate_deg_s", o.max_rate_deg_s},
                     {"peak_speed_m_s", sequence.speed().peak_m_s},
                     {"mean_speed_m_s", sequence.speed().mean_m_s},
                     {"peak_rate_deg_s", sequence.speed().peak_deg_s},
                     {"mean_rate_deg_s", sequence.speed().mean_deg_s}};
  j["num_frames"] = o.num_frames;
  j["seed"] = o.seed;
  j["fps"] = o.fps;
  j["start_time_s"] = o.start_time_s;
  j["depth_time_offset_s"] = o.depth_time_offset_s;
  j["depth_stamp_offset_s"] = o.depth_stamp_offset_s;
  j["timestamp_jitter_s"] = o.timestamp_jitter_s;
  j["mesh_max_edge_m"] = o.mesh_max_edge_m;
  const CameraIntrinsics& c = o.camera;
  j["camera"] = {{"name", c.name}, {"width", c.width}, {"height", c.height},
                 {"fx", c.fx},     {"fy", c.fy},       {"cx", c.cx},
                 {"cy", c.cy},     {"k1", c.k1},       {"k2", c.k2},
                 {"p1", c.p1},     {"p2", c.p2},       {"k3", c.k3}};
  j["depth_camera"] = "camera without distortion (registered to colour)";
  j["sensor"] = {{"range_limits", s.range_limits},
                 {"min_depth_m", s.min_depth_m},
                 {"max_depth_m", s.max_depth_m},
                 {"grazing_dropout", s.grazing_dropout},
                 {"grazing_start_deg", s.grazing_start_deg},
                 {"grazing_full_deg", s.grazing_full_deg},
                 {"edge_dropout", s.edge_dropout},
                 {"edge_jump_m", s.edge_jump_m},
                 {"edge_jump_ratio", s.edge_jump_ratio},
                 {"edge_dropout_px", s.edge_dropout_px},
                 {"edge_dropout_probability", s.edge_dropout_probability},
                 {"axial_noise", s.axial_noise},
                 {"noise_sigma_a_m", s.noise_sigma_a_m},
                 {"noise_sigma_b_per_m", s.noise_sigma_b_per_m},
                 {"noise_sigma_c_m", s.noise_sigma_c_m},
                 {"quantize_disparity", s.quantize_disparity},
                 {"baseline_m", s.baseline_m},
                 {"disparity_focal_px", s.disparity_focal_px},
                 {"disparity_step_px", s.disparity_step_px},
                 {"speckle_holes", s.speckle_holes},
                 {"speckle_holes_per_frame", s.speckle_holes_per_frame},
                 {"speckle_max_radius_px", s.speckle_max_radius_px},
                 {"depth_file_scale", s.depth_file_scale},
                 {"motion_blur_samples", s.motion_blur_samples},
                 {"exposure_s", s.exposure_s},
                 {"gain_changes", s.gain_changes},
                 {"gain_amplitude", s.gain_amplitude},
                 {"gain_period_s", s.gain_period_s},
                 {"color_noise", s.color_noise},
                 {"color_noise_sigma", s.color_noise_sigma}};
  const Scene& scene = sequence.scene();
  ordered_json prims = ordered_json::array();
  for (const Primitive& p : scene.primitives) {
    const Eigen::Quaterniond& q = p.world_from_object.rotation();
    prims.push_back({{"name", p.name},
                     {"type", PrimitiveTypeName(p.type)},
                     {"world_from_object",
                      {{"q_xyzw", {q.x(), q.y(), q.z(), q.w()}},
                       {"t", Vec(p.world_from_object.translation())}}},
                     {"size_m", Vec(p.size)},
                     {"material",
                      {{"texture", TextureTypeName(p.material.type)},
                       {"color_a", Vec(p.material.color_a)},
                       {"color_b", Vec(p.material.color_b)},
                       {"scale_m", p.material.scale_m},
                       {"octaves", p.material.octaves},
                       {"seed", p.material.seed},
                       {"lit", p.material.lit}}}});
  }
  ordered_json lights = ordered_json::array();
  for (const PointLight& l : scene.lights) {
    lights.push_back({{"position_m", Vec(l.position_in_world)},
                      {"intensity", l.intensity},
                      {"falloff", l.falloff}});
  }
  j["world"] = {{"up", "+z"},
                {"ambient", scene.ambient},
                {"primitives", prims},
                {"lights", lights}};
  j["reproduce"] = "bundlekit synth --scene " + ScenePresetName(o.scene) +
                   " --trajectory " +
                   TrajectoryPresetName(o.trajectory.preset) + " --frames " +
                   std::to_string(o.num_frames) + " --seed " +
                   std::to_string(o.seed) + " --camera " + o.camera.name +
                   " --motion-blur " + std::to_string(s.motion_blur_samples) +
                   " (noise: the 'sensor' settings above)";
  return j.dump(2) + "\n";
}

Status WriteSyntheticSequence(const SyntheticSequence& sequence,
                              const std::string& dir,
                              const SynthWriteOptions& options) {
  BUNDLE_RETURN_IF_ERROR(CreateDirectories(JoinPath(dir, "rgb")));
  BUNDLE_RETURN_IF_ERROR(CreateDirectories(JoinPath(dir, "depth")));
  const int n = sequence.NumFrames();
  const double depth_scale = sequence.options().sensor.depth_file_scale;

  std::string rgb_list = ListHeader(sequence, "color images");
  std::string depth_list = ListHeader(sequence, "depth maps");
  std::vector<std::string> rgb_names(n);
  std::vector<std::string> depth_names(n);
  for (int i = 0; i < n; ++i) {
    const FrameInfo& f = sequence.Frame(i);
    rgb_names[i] = "rgb/" + TumTimestampString(f.timestamp) + ".png";
    depth_names[i] = "depth/" + TumTimestampString(f.depth_timestamp) + ".png";
    rgb_list += TumTimestampString(f.timestamp) + " " + rgb_names[i] + "\n";
    depth_list +=
        TumTimestampString(f.depth_timestamp) + " " + depth_names[i] + "\n";
  }

  // Frames render and encode in parallel, each on one thread (PNG encoding
  // is serial, so this keeps both cores busy); progress advances per batch.
  const int batch = ResolveNumThreads(options.num_threads);
  Progress progress("synth", n, options.show_progress);
  std::vector<Status> statuses(batch);
  for (int begin = 0; begin < n; begin += batch) {
    const int end = std::min(n, begin + batch);
    ParallelFor(begin, end, batch, [&](int64_t i) {
      const SyntheticFrame frame = sequence.Render(static_cast<int>(i), 1);
      Status status =
          WriteColorImage(JoinPath(dir, rgb_names[i]), frame.frame.color);
      if (status.ok()) {
        status = WriteDepthImage(JoinPath(dir, depth_names[i]),
                                 frame.frame.depth, depth_scale);
      }
      statuses[i - begin] = status;
    });
    for (int k = 0; k < end - begin; ++k) {
      BUNDLE_RETURN_IF_ERROR(statuses[k]);
    }
    progress.Advance(end - begin);
  }
  progress.Finish();

  BUNDLE_RETURN_IF_ERROR(
      WriteFileAtomically(JoinPath(dir, "rgb.txt"), rgb_list));
  BUNDLE_RETURN_IF_ERROR(
      WriteFileAtomically(JoinPath(dir, "depth.txt"), depth_list));
  BUNDLE_RETURN_IF_ERROR(WriteTumTrajectory(JoinPath(dir, "groundtruth.txt"),
                                            sequence.GroundTruth()));
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(
      JoinPath(dir, "camera.yaml"), CameraToYaml(sequence.color_camera())));
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(dir, "scene.json"),
                                             SceneDescriptionJson(sequence)));
  if (options.write_mesh) {
    BUNDLE_RETURN_IF_ERROR(
        WritePly(JoinPath(dir, "gt_mesh.ply"), sequence.GtMesh()));
  }
  return Status::Ok();
}

}  // namespace bundle
