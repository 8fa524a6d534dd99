// Smooth, hand-held-like camera trajectories for the synthetic scenes.
//
// A trajectory is a continuous function of time, so colour frames, depth
// frames (taken a few ms later) and motion-blur sub-samples all come from the
// same motion. Poses are world_from_cam of the colour camera (x right, y down,
// z forward), in the scene's world frame (z up).
//
//   loop:  one turn around the scene's orbit (looking at its target, or ahead
//          along a corridor) over `duration_s`; returns near its start (the
//          base path is closed, the hand-held shake is not periodic).
//   sweep: mostly translation over the desk and back, small rotations.
//   fast:  stays near one spot and swings the view, peak angular rate about
//          fast_peak_rate_deg_s.
// Every trajectory adds a seeded sum-of-sinusoids shake.
#ifndef LIBBUNDLE_SYNTH_TRAJECTORY_H_
#define LIBBUNDLE_SYNTH_TRAJECTORY_H_

#include <cstdint>
#include <string>

#include "libbundle/geometry/pose.h"
#include "libbundle/synth/scene.h"
#include "libbundle/util/enum_names.h"
#include "libbundle/util/status.h"

namespace bundle {

enum class TrajectoryPreset { kLoop, kSweep, kFast };

inline constexpr EnumName<TrajectoryPreset> kTrajectoryPresetNames[] = {
    {TrajectoryPreset::kLoop, "loop"},
    {TrajectoryPreset::kSweep, "sweep"},
    {TrajectoryPreset::kFast, "fast"}};

std::string TrajectoryPresetName(TrajectoryPreset preset);
// "loop" | "sweep" | "fast"; InvalidArgument naming the allowed values.
StatusOr<TrajectoryPreset> ParseTrajectoryPreset(const std::string& name);

struct TrajectoryOptions {
  TrajectoryPreset preset = TrajectoryPreset::kLoop;
  // Time the base motion spans: the loop closes and the sweep returns after
  // it, seconds. SyntheticSequence sets it to the sequence length.
  double duration_s = 3.0;
  // Amplitude of the hand-held shake: translation (metres, per axis) and
  // rotation (degrees, per axis). 0 disables it.
  double shake_translation_m = 0.01;
  double shake_rotation_deg = 1.0;
  // Peak angular rate of the fast preset's swings, degrees per second.
  double fast_peak_rate_deg_s = 60.0;
  // Seed of the shake's phases and frequencies.
  uint64_t seed = 0;

  // Messages name the key, e.g. "trajectory.duration_s = 0; must be > 0".
  bool Validate(std::string* error) const;
};

class SyntheticTrajectory {
 public:
  SyntheticTrajectory(const SceneAnchors& anchors,
                      const TrajectoryOptions& options);

  // Colour camera pose at time t (seconds from the first frame; defined for
  // every t, also outside [0, duration_s]).
  Pose3d WorldFromCam(double t) const;

  const TrajectoryOptions& options() const { return options_; }

 private:
  struct Sinusoid {
    double amplitude;
    double frequency_hz;
    double phase;
  };
  // Sum of the three sinusoids of one shake channel (0-5) at time t.
  double Shake(int channel, double t) const;

  SceneAnchors anchors_;
  TrajectoryOptions options_;
  Sinusoid shake_[6][3];
};

// Speeds of a trajectory over [t0, t1] from poses sampled every step_s
// (finite differences between consecutive samples).
struct TrajectorySpeed {
  double peak_m_s = 0.0;  // camera centre, metres per second
  double mean_m_s = 0.0;
  double peak_deg_s = 0.0;  // rotation angle rate, degrees per second
  double mean_deg_s = 0.0;
};
TrajectorySpeed MeasureSpeed(const SyntheticTrajectory& trajectory, double t0,
                             double t1, double step_s = 1.0 / 240.0);

// Camera rotation (world_from_cam) looking from `eye` at `target` with world
// +z up: camera x right, y down, z forward.
Matrix3d LookAtRotation(const Vector3d& eye, const Vector3d& target);

}  // namespace bundle

#endif  // LIBBUNDLE_SYNTH_TRAJECTORY_H_
