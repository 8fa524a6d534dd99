#include "libbundle/synth/trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "libbundle/synth/texture.h"

namespace bundle {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

Matrix3d RotationAboutCamAxes(double pitch, double yaw, double roll) {
  // Camera axes: x right (pitch), y down (yaw), z forward (roll).
  return (Eigen::AngleAxisd(yaw, Vector3d::UnitY()) *
          Eigen::AngleAxisd(pitch, Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll, Vector3d::UnitZ()))
      .toRotationMatrix();
}

}  // namespace

std::string TrajectoryPresetName(TrajectoryPreset preset) {
  return EnumToName(kTrajectoryPresetNames, preset);
}

StatusOr<TrajectoryPreset> ParseTrajectoryPreset(const std::string& name) {
  TrajectoryPreset preset{};
  if (EnumFromName(kTrajectoryPresetNames, name, &preset)) return preset;
  return InvalidArgument("trajectory = '" + name + "'; must be one of " +
                         EnumNameList(kTrajectoryPresetNames));
}

bool TrajectoryOptions::Validate(std::string* error) const {
  std::ostringstream msg;
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) {
    msg << "trajectory.duration_s = " << duration_s << "; must be > 0";
  } else if (!(shake_translation_m >= 0.0 && shake_translation_m <= 0.2)) {
    msg << "trajectory.shake_translation_m = " << shake_translation_m
        << "; must be in [0, 0.2]";
  } else if (!(shake_rotation_deg >= 0.0 && shake_rotation_deg <= 10.0)) {
    msg << "trajectory.shake_rotation_deg = " << shake_rotation_deg
        << "; must be in [0, 10]";
  } else if (!(fast_peak_rate_deg_s > 0.0 && fast_peak_rate_deg_s <= 720.0)) {
    msg << "trajectory.fast_peak_rate_deg_s = " << fast_peak_rate_deg_s
        << "; must be in (0, 720]";
  } else {
    return true;
  }
  if (error != nullptr) *error = msg.str();
  return false;
}

Matrix3d LookAtRotation(const Vector3d& eye, const Vector3d& target) {
  const Vector3d forward = (target - eye).normalized();
  Vector3d right = forward.cross(Vector3d::UnitZ());
  if (right.norm() < 1e-9) right = Vector3d::UnitX();
  right.normalize();
  const Vector3d down = forward.cross(right);
  Matrix3d R;
  R.col(0) = right;
  R.col(1) = down;
  R.col(2) = forward;
  return R;
}

SyntheticTrajectory::SyntheticTrajectory(const SceneAnchors& anchors,
                                         const TrajectoryOptions& options)
    : anchors_(anchors), options_(options) {
  // Channels 0-2 translate (metres), 3-5 rotate (radians).
  for (int c = 0; c < 6; ++c) {
    const double amplitude = c < 3 ? options.shake_translation_m
                                   : options.shake_rotation_deg * kDegToRad;
    double weight_sum = 0.0;
    for (int k = 0; k < 3; ++k) {
      const uint64_t h = internal::HashCombine(
          internal::HashCombine(options.seed, 1000 + c), k);
      Sinusoid& s = shake_[c][k];
      s.amplitude = 0.5 + 0.5 * internal::HashToUnit(h);
      weight_sum += s.amplitude;
      // Frequencies of hand tremor and gait: 0.3 - 1.8 Hz.
      s.frequency_hz =
          0.3 + 0.5 * k + 0.5 * internal::HashToUnit(internal::Hash64(h + 1));
      s.phase = 2.0 * M_PI * internal::HashToUnit(internal::Hash64(h + 2));
    }
    for (int k = 0; k < 3; ++k) {
      shake_[c][k].amplitude *= amplitude / weight_sum;
    }
  }
}

double SyntheticTrajectory::Shake(int channel, double t) const {
  double sum = 0.0;
  for (const Sinusoid& s : shake_[channel]) {
    sum += s.amplitude * std::sin(2.0 * M_PI * s.frequency_hz * t + s.phase);
  }
  return sum;
}

Pose3d SyntheticTrajectory::WorldFromCam(double t) const {
  const SceneAnchors& a = anchors_;
  const double phase = t / options_.duration_s;
  const double two_pi = 2.0 * M_PI;
  Vector3d eye = Vector3d::Zero();
  Matrix3d world_from_cam = Matrix3d::Identity();
  switch (options_.preset) {
    case TrajectoryPreset::kLoop: {
      // Start on the -y side of the orbit and go around once.
      const double theta = -0.5 * M_PI + two_pi * phase;
      eye = Vector3d(a.orbit_center.x() + a.orbit_radii.x() * std::cos(theta),
                     a.orbit_center.y() + a.orbit_radii.y() * std::sin(theta),
                     a.eye_height + 0.08 * std::sin(2.0 * two_pi * phase));
      Vector3d target;
      if (a.look_ahead) {
        const double ahead = theta + two_pi * a.look_ahead_phase;
        target = Vector3d(
            a.orbit_center.x() +
                a.look_ahead_scale * a.orbit_radii.x() * std::cos(ahead),
            a.orbit_center.y() +
                a.look_ahead_scale * a.orbit_radii.y() * std::sin(ahead),
            a.look_target.z());
      } else {
        target = a.look_target + Vector3d(0.15 * std::sin(3.0 * two_pi * phase),
                                          0.1 * std::cos(2.0 * two_pi * phase),
                                          0.05 * std::sin(two_pi * phase));
      }
      world_from_cam = LookAtRotation(eye, target);
      break;
    }
    case TrajectoryPreset::kSweep: {
      const double s = 0.5 - 0.5 * std::cos(two_pi * phase);
      eye = a.sweep_start + s * (a.sweep_end - a.sweep_start) +
            Vector3d(0.0, 0.05 * std::sin(two_pi * phase),
                     0.04 * std::sin(2.0 * two_pi * phase));
      world_from_cam =
          LookAtRotation(eye, eye + a.sweep_view_direction) *
          RotationAboutCamAxes(2.0 * kDegToRad * std::sin(two_pi * phase),
                               3.0 * kDegToRad * std::sin(two_pi * phase + 1.0),
                               0.0);
      break;
    }
    case TrajectoryPreset::kFast: {
      // Near the loop's start, drifting slowly; the view swings in yaw and
      // pitch at 0.35 and 0.55 Hz with amplitudes that give the peak rate.
      const double theta = -0.5 * M_PI + 0.25 * std::sin(two_pi * phase);
      eye = Vector3d(a.orbit_center.x() + a.orbit_radii.x() * std::cos(theta),
                     a.orbit_center.y() + a.orbit_radii.y() * std::sin(theta),
                     a.eye_height);
      const double peak = options_.fast_peak_rate_deg_s * kDegToRad;
      const double f_yaw = 0.35;
      const double f_pitch = 0.55;
      const double yaw =
          0.85 * peak / (two_pi * f_yaw) * std::sin(two_pi * f_yaw * t);
      const double pitch = 0.35 * peak / (two_pi * f_pitch) *
                           std::sin(two_pi * f_pitch * t + 0.7);
      world_from_cam = LookAtRotation(eye, a.look_target) *
                       RotationAboutCamAxes(pitch, yaw, 0.0);
      break;
    }
  }
  eye += Vector3d(Shake(0, t), Shake(1, t), Shake(2, t));
  world_from_cam = world_from_cam *
                   RotationAboutCamAxes(Shake(3, t), Shake(4, t), Shake(5, t));
  return Pose3d(world_from_cam, eye);
}

TrajectorySpeed MeasureSpeed(const SyntheticTrajectory& trajectory, double t0,
                             double t1, double step_s) {
  TrajectorySpeed speed;
  const int steps =
      std::max(1, static_cast<int>(std::ceil((t1 - t0) / step_s)));
  const double dt = (t1 - t0) / steps;
  if (!(dt > 0.0)) return speed;
  Pose3d previous = trajectory.WorldFromCam(t0);
  for (int k = 1; k <= steps; ++k) {
    const Pose3d current = trajectory.WorldFromCam(t0 + k * dt);
    const double m_s =
        (current.translation() - previous.translation()).norm() / dt;
    const double deg_s =
        Eigen::AngleAxisd(previous.rotation().inverse() * current.rotation())
            .angle() /
        kDegToRad / dt;
    speed.peak_m_s = std::max(speed.peak_m_s, m_s);
    speed.peak_deg_s = std::max(speed.peak_deg_s, deg_s);
    speed.mean_m_s += m_s / steps;
    speed.mean_deg_s += deg_s / steps;
    previous = current;
  }
  return speed;
}

}  // namespace bundle
