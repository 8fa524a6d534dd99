#include "libbundle/synth/synthetic_sequence.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "libbundle/synth/texture.h"

namespace bundle {
namespace {

double RoundToMicroseconds(double t) { return std::round(t * 1e6) / 1e6; }

// Keys of the per-frame random streams.
uint64_t FrameKey(uint64_t seed, int index) {
  return internal::HashCombine(internal::HashCombine(seed, 0x5e9a11ULL),
                               static_cast<uint64_t>(index));
}

}  // namespace

std::string TumTimestampString(double timestamp) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6f", timestamp);
  return buffer;
}

bool SyntheticSequenceOptions::Validate(std::string* error) const {
  std::ostringstream msg;
  std::string child;
  if (num_frames < 1) {
    msg << "synth.num_frames = " << num_frames << "; must be >= 1";
  } else if (!(fps > 0.0 && fps <= 1000.0)) {
    msg << "synth.fps = " << fps << "; must be in (0, 1000]";
  } else if (!std::isfinite(start_time_s) || start_time_s < 0.0) {
    msg << "synth.start_time_s = " << start_time_s
        << "; must be finite and >= 0";
  } else if (!(std::abs(depth_time_offset_s) < 0.02)) {
    // The TUM reader pairs colour and depth within 0.02 s.
    msg << "synth.depth_time_offset_s = " << depth_time_offset_s
        << "; must be in (-0.02, 0.02)";
  } else if (!(std::abs(depth_stamp_offset_s) < 0.02)) {
    msg << "synth.depth_stamp_offset_s = " << depth_stamp_offset_s
        << "; must be in (-0.02, 0.02)";
  } else if (!(timestamp_jitter_s >= 0.0 && timestamp_jitter_s < 0.25 / fps &&
               std::abs(depth_time_offset_s) + 2 * timestamp_jitter_s < 0.02)) {
    msg << "synth.timestamp_jitter_s = " << timestamp_jitter_s
        << "; must be >= 0, < 0.25 / fps and keep |depth_time_offset_s| + 2 "
           "jitter < 0.02";
  } else if (!(mesh_max_edge_m >= 0.001 && mesh_max_edge_m <= 1.0)) {
    msg << "synth.mesh_max_edge_m = " << mesh_max_edge_m
        << "; must be in [0.001, 1]";
  } else if (!camera.Validate(&child)) {
    msg << "synth." << child;
  } else if (!sensor.Validate(&child)) {
    msg << "synth." << child;
  } else if (!(max_speed_m_s >= 0.0 && std::isfinite(max_speed_m_s))) {
    msg << "synth.max_speed_m_s = " << max_speed_m_s
        << "; must be >= 0 (0 = no limit)";
  } else if (!(max_rate_deg_s >= 0.0 && std::isfinite(max_rate_deg_s))) {
    msg << "synth.max_rate_deg_s = " << max_rate_deg_s
        << "; must be >= 0 (0 = no limit)";
  } else if (!(trajectory.duration_s >= 0.0)) {
    msg << "synth.trajectory.duration_s = " << trajectory.duration_s
        << "; must be >= 0 (0 = the sequence's length)";
  } else {
    TrajectoryOptions t = trajectory;
    if (t.duration_s == 0.0) t.duration_s = 1.0;
    if (t.Validate(&child)) return true;
    msg << "synth." << child;
  }
  if (error != nullptr) *error = msg.str();
  return false;
}

StatusOr<std::unique_ptr<SyntheticSequence>> SyntheticSequence::Create(
    const SyntheticSequenceOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  return std::unique_ptr<SyntheticSequence>(new SyntheticSequence(options));
}

SyntheticSequence::SyntheticSequence(const SyntheticSequenceOptions& options)
    : options_(options) {
  scene_ = std::make_unique<Scene>(
      MakeScene(options.scene, static_cast<uint32_t>(options.seed)));
  renderer_ = std::make_unique<Renderer>(*scene_, options.camera);
  TrajectoryOptions trajectory = options.trajectory;
  if (trajectory.duration_s == 0.0) {
    trajectory.duration_s = std::max(1, options.num_frames - 1) / options.fps;
  }
  trajectory.seed = internal::HashCombine(options.seed, 0x7a7ULL);
  trajectory_ =
      std::make_unique<SyntheticTrajectory>(scene_->anchors, trajectory);
  const double span_s = std::max(1, options.num_frames - 1) / options.fps;
  speed_ = MeasureSpeed(*trajectory_, 0.0, span_s);
  // Slow the base motion until the peaks are within the limits (the shake
  // does not slow, so a few rounds; a limit below the shake's own speed is
  // met as closely as 30 rounds get).
  for (int round = 0; round < 30; ++round) {
    double factor = 1.0;
    if (options.max_speed_m_s > 0.0) {
      factor = std::max(factor, speed_.peak_m_s / options.max_speed_m_s);
    }
    if (options.max_rate_deg_s > 0.0) {
      factor = std::max(factor, speed_.peak_deg_s / options.max_rate_deg_s);
    }
    if (factor <= 1.0) break;
    factor = std::min(factor * 1.02, 4.0);
    trajectory.duration_s *= factor;
    trajectory.fast_peak_rate_deg_s /= factor;
    trajectory_ =
        std::make_unique<SyntheticTrajectory>(scene_->anchors, trajectory);
    speed_ = MeasureSpeed(*trajectory_, 0.0, span_s);
  }

  const std::string name = ScenePresetName(options.scene) + "/" +
                           TrajectoryPresetName(trajectory.preset) + "/seed" +
                           std::to_string(options.seed);
  info_.format = "synthetic";
  info_.path = "synthetic:" + name;
  info_.camera = options.camera;
  info_.camera_reason =
      "the synthetic scene's camera (" + options.camera.name + ")";
  info_.depth_scale = options.sensor.depth_file_scale;
  info_.timestamp_source =
      "synthetic clock, " + std::to_string(options.fps) + " Hz";
  info_.association = "rendered in pairs; depth " +
                      std::to_string(options.depth_time_offset_s * 1e3) +
                      " ms after colour";
  info_.groundtruth_path = "";
  info_.num_gt_poses = options.num_frames;
  info_.num_gt_exact = options.num_frames;
  info_.notes.push_back(
      "depth is rendered at the depth timestamp; interpolate the GT to it");
  if (options.camera.HasDistortion()) {
    info_.notes.push_back(
        "colour images are distorted; depth follows the undistorted camera");
  }

  const uint64_t jitter_key = internal::HashCombine(options.seed, 0x71ULL);
  frames_.resize(options.num_frames);
  depth_times_.resize(options.num_frames);
  for (int i = 0; i < options.num_frames; ++i) {
    auto jitter = [&](uint64_t stream) {
      return options.timestamp_jitter_s *
             (2.0 * internal::HashToUnit(internal::HashCombine(
                        internal::HashCombine(jitter_key, stream), i)) -
              1.0);
    };
    FrameInfo& f = frames_[i];
    f.index = i;
    f.timestamp =
        RoundToMicroseconds(options.start_time_s + i / options.fps + jitter(1));
    depth_times_[i] = RoundToMicroseconds(
        f.timestamp + options.depth_time_offset_s + jitter(2));
    f.depth_timestamp =
        RoundToMicroseconds(depth_times_[i] + options.depth_stamp_offset_s);
    f.color_path = "synthetic:rgb/" + TumTimestampString(f.timestamp) + ".png";
    f.depth_path =
        "synthetic:depth/" + TumTimestampString(f.depth_timestamp) + ".png";
    f.world_from_cam_gt = WorldFromCamAt(f.timestamp);
    f.gt_interpolated = false;
  }
}

const FrameInfo& SyntheticSequence::Frame(int index) const {
  CHECK_GE(index, 0);
  CHECK_LT(index, NumFrames());
  return frames_[index];
}

Pose3d SyntheticSequence::WorldFromCamAt(double timestamp) const {
  return trajectory_->WorldFromCam(timestamp - options_.start_time_s);
}

Pose3d SyntheticSequence::WorldFromCam(int index) const {
  return *Frame(index).world_from_cam_gt;
}

Pose3d SyntheticSequence::WorldFromDepthCam(int index) const {
  return WorldFromCamAt(DepthTime(index));
}

double SyntheticSequence::DepthTime(int index) const {
  CHECK_GE(index, 0);
  CHECK_LT(index, NumFrames());
  return depth_times_[index];
}

Trajectory SyntheticSequence::GroundTruth() const {
  Trajectory gt;
  gt.reserve(frames_.size());
  for (const FrameInfo& f : frames_) {
    StampedPose p;
    p.timestamp = f.timestamp;
    p.world_from_cam = *f.world_from_cam_gt;
    gt.push_back(p);
  }
  return gt;
}

TriangleMesh SyntheticSequence::GtMesh() const {
  return BuildSceneMesh(*scene_, options_.mesh_max_edge_m);
}

SyntheticFrame SyntheticSequence::Render(int index, int num_threads) const {
  const FrameInfo& info = Frame(index);
  const SensorOptions& sensor = options_.sensor;
  const uint64_t key = FrameKey(options_.seed, index);
  SyntheticFrame out;
  out.frame.info = info;
  out.world_from_depth_cam = WorldFromDepthCam(index);

  cv::Mat rgb;
  const int samples = sensor.motion_blur_samples;
  if (samples <= 1) {
    renderer_->RenderColor(*info.world_from_cam_gt, num_threads, &rgb);
  } else {
    rgb =
        cv::Mat::zeros(options_.camera.height, options_.camera.width, CV_32FC3);
    for (int s = 0; s < samples; ++s) {
      const double t =
          info.timestamp + sensor.exposure_s * ((s + 0.5) / samples - 0.5);
      renderer_->AccumulateColor(WorldFromCamAt(t), 1.0f / samples, num_threads,
                                 &rgb);
    }
  }
  ApplyColorModel(sensor, rgb, info.timestamp - options_.start_time_s,
                  options_.seed, key, num_threads, &out.frame.color);

  cv::Mat cos_incidence;
  renderer_->RenderDepth(out.world_from_depth_cam, num_threads,
                         &out.frame.depth, &cos_incidence);
  ApplyDepthModel(sensor, cos_incidence, key, num_threads, &out.frame.depth);
  return out;
}

StatusOr<RgbdFrame> SyntheticSequence::ReadFrame(int index) const {
  if (index < 0 || index >= NumFrames()) {
    return InvalidArgument("frame " + std::to_string(index) +
                           " out of range; the sequence has " +
                           std::to_string(NumFrames()) + " frames");
  }
  return Render(index, options_.num_threads).frame;
}

}  // namespace bundle
