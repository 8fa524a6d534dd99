// A synthetic RGB-D sequence with exact ground truth, rendered on demand:
// the in-memory SequenceReader the pipeline, the demo and the tests use when
// no recorded sequence is given (nothing touches the disk).
//
// Timing (30 Hz by default): colour frame i is taken at
//   timestamp_i = start_time_s + i / fps + jitter_i,
// its depth image at depth_timestamp_i = timestamp_i + depth_time_offset_s +
// jitter'_i (|jitter| <= timestamp_jitter_s, seeded), like the TUM Kinect
// recordings; the stamp written for it (FrameInfo::depth_timestamp) is that
// time + depth_stamp_offset_s (0: the stamps are right; else a recording
// whose depth clock is off by a constant). Timestamps are rounded to
// microseconds, as TUM files hold them. The ground truth
// (FrameInfo::world_from_cam_gt) is the colour camera's world_from_cam at
// timestamp_i; the depth image is rendered from the colour camera's pose at
// depth_timestamp_i (registered depth, taken a few ms later), so using the
// colour pose for the depth is off by the motion in between, exactly as with
// real data; interpolate the GT to the depth timestamp.
//
// Cameras: SequenceInfo::camera is the colour camera (its distortion, if any,
// is in the colour images); the depth images follow camera.Undistorted().
// Depth is the Kinect model of sensor_model.h (or exact with
// SensorOptions::None()), rounded to 1/5000 m like the 16-bit PNGs.
//
// Determinism: the same options (seed included) give the same images and
// poses bit for bit, for any thread count.
#ifndef LIBBUNDLE_SYNTH_SYNTHETIC_SEQUENCE_H_
#define LIBBUNDLE_SYNTH_SYNTHETIC_SEQUENCE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/geometry/triangle_mesh.h"
#include "libbundle/io/sequence.h"
#include "libbundle/synth/renderer.h"
#include "libbundle/synth/scene.h"
#include "libbundle/synth/sensor_model.h"
#include "libbundle/synth/trajectory.h"
#include "libbundle/util/status.h"

namespace bundle {

struct SyntheticSequenceOptions {
  ScenePreset scene = ScenePreset::kRoom;
  // Preset and shake of the camera motion. duration_s = 0 means the
  // sequence's length, (num_frames - 1) / fps (the loop closes on the last
  // frame).
  TrajectoryOptions trajectory;
  // Speed limits over the sequence (0 = none): the base motion is slowed
  // (trajectory.duration_s stretched beyond the sequence, so a loop covers
  // only part of its orbit; the fast preset's swing rate lowered) until the
  // peak camera speed, shake included, is within both. Hand-held, as TUM
  // fr1: 0.5 m/s and 60 deg/s. Today's presets without limits move far
  // faster (loop of 300 frames: ~2.4 m/s).
  double max_speed_m_s = 0.0;   // metres per second
  double max_rate_deg_s = 0.0;  // degrees per second
  int num_frames = 90;
  // Seeds the textures, the shake and the sensor noise.
  uint64_t seed = 0;
  double fps = 30.0;                   // frames per second
  double start_time_s = 1700000000.0;  // timestamp of frame 0, seconds
  double depth_time_offset_s = 0.006;  // depth after colour, seconds
  // Error of the depth stamps: FrameInfo::depth_timestamp is the time the
  // depth was rendered at + this, seconds.
  double depth_stamp_offset_s = 0.0;
  double timestamp_jitter_s = 0.001;  // uniform, seconds; < 0.25 / fps
  // Colour camera; Brown-Conrady terms distort the colour images only.
  CameraIntrinsics camera;
  SensorOptions sensor;
  // Longest edge of the GT mesh's triangles, metres.
  double mesh_max_edge_m = 0.02;
  // Threads for rendering one frame; <= 0: all.
  int num_threads = 0;

  // Validates this struct and its children (camera, sensor, trajectory).
  // Messages name the key, e.g. "synth.num_frames = 0; must be >= 1".
  bool Validate(std::string* error) const;
};

// One rendered frame with everything the renderer knew.
struct SyntheticFrame {
  RgbdFrame frame;  // images + info (GT = colour pose at the timestamp)
  Pose3d world_from_depth_cam;  // pose the depth was rendered from
};

class SyntheticSequence : public SequenceReader {
 public:
  // InvalidArgument (the Validate message) for bad options.
  static StatusOr<std::unique_ptr<SyntheticSequence>> Create(
      const SyntheticSequenceOptions& options);

  // SequenceReader. ReadFrame renders (thread-safe; each call renders with
  // options.num_threads threads).
  const SequenceInfo& info() const override { return info_; }
  int NumFrames() const override { return static_cast<int>(frames_.size()); }
  const FrameInfo& Frame(int index) const override;
  StatusOr<RgbdFrame> ReadFrame(int index) const override;

  // Renders frame `index` (0 <= index < NumFrames(), CHECKed) with
  // `num_threads` threads (<= 0: all).
  SyntheticFrame Render(int index, int num_threads) const;

  // Exact colour-camera pose at any timestamp (seconds, same clock as the
  // frames).
  Pose3d WorldFromCamAt(double timestamp) const;
  // GT of frame `index` (the colour camera at its timestamp).
  Pose3d WorldFromCam(int index) const;
  // The pose frame `index`'s depth was rendered from (at its true depth
  // time, DepthTime).
  Pose3d WorldFromDepthCam(int index) const;
  // The time frame `index`'s depth was rendered at, seconds:
  // depth_timestamp - depth_stamp_offset_s.
  double DepthTime(int index) const;
  // The GT trajectory at the colour timestamps (what groundtruth.txt holds).
  Trajectory GroundTruth() const;

  // Triangulated scene with vertex colours (mesh_max_edge_m).
  TriangleMesh GtMesh() const;

  const SyntheticSequenceOptions& options() const { return options_; }
  const Scene& scene() const { return *scene_; }
  const Renderer& renderer() const { return *renderer_; }
  const SyntheticTrajectory& trajectory() const { return *trajectory_; }
  // Speeds of trajectory() over the frames' time span.
  const TrajectorySpeed& speed() const { return speed_; }
  // Colour camera (may be distorted) and the pinhole depth camera.
  const CameraIntrinsics& color_camera() const { return options_.camera; }
  CameraIntrinsics depth_camera() const {
    return options_.camera.Undistorted();
  }

 private:
  explicit SyntheticSequence(const SyntheticSequenceOptions& options);

  SyntheticSequenceOptions options_;
  std::unique_ptr<Scene> scene_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<SyntheticTrajectory> trajectory_;
  TrajectorySpeed speed_;
  SequenceInfo info_;
  std::vector<FrameInfo> frames_;
  std::vector<double> depth_times_;  // per frame, DepthTime
};

// Shortest "%.6f"-style TUM name of a timestamp ("1700000000.033333").
std::string TumTimestampString(double timestamp);

}  // namespace bundle

#endif  // LIBBUNDLE_SYNTH_SYNTHETIC_SEQUENCE_H_
