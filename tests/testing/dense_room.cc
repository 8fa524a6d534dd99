#include "tests/testing/dense_room.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bundle {
namespace testing {
namespace {

double Texture(const Vector3d& p) {
  return 0.5 + 0.2 * std::sin(2.1 * p.x() + 0.3) * std::cos(1.7 * p.y()) +
         0.15 * std::sin(1.3 * p.z() + 1.1 * p.x()) +
         0.1 * std::cos(2.9 * p.y() - 0.7 * p.z());
}

}  // namespace

CameraIntrinsics DenseCamera(int width, int height) {
  return CameraIntrinsics().Scaled(width, height).Undistorted();
}

DenseFrame RenderRoom(const Pose3d& world_from_cam,
                      const CameraIntrinsics& camera, double half_size) {
  DenseFrame frame;
  frame.camera = camera;
  frame.width = camera.width;
  frame.height = camera.height;
  const int n = frame.NumPixels();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  frame.depth.assign(n, 0.0f);
  frame.normals.assign(n, Vector3f::Zero());
  frame.intensity.assign(n, nan);
  frame.gradient_u.assign(n, nan);
  frame.gradient_v.assign(n, nan);
  const Matrix3d R = world_from_cam.RotationMatrix();
  const Vector3d origin = world_from_cam.translation();
  for (int v = 0; v < frame.height; ++v) {
    for (int u = 0; u < frame.width; ++u) {
      const Vector3d ray_in_cam = camera.Unproject<double>(u, v, 1.0);
      const Vector3d ray = R * ray_in_cam;
      double best = std::numeric_limits<double>::infinity();
      int best_axis = -1;
      for (int axis = 0; axis < 3; ++axis) {
        if (std::abs(ray[axis]) < 1e-12) continue;
        const double wall = ray[axis] > 0 ? half_size : -half_size;
        const double t = (wall - origin[axis]) / ray[axis];
        if (t > 0 && t < best) {
          best = t;
          best_axis = axis;
        }
      }
      if (best_axis < 0) continue;
      const std::size_t index = frame.Index(u, v);
      const Vector3d hit = origin + best * ray;
      Vector3d normal_in_world = Vector3d::Zero();
      normal_in_world[best_axis] = ray[best_axis] > 0 ? -1.0 : 1.0;
      frame.depth[index] = static_cast<float>(best);  // ray z = 1
      frame.normals[index] = (R.transpose() * normal_in_world).cast<float>();
      frame.intensity[index] = static_cast<float>(Texture(hit));
    }
  }
  for (int v = 1; v + 1 < frame.height; ++v) {
    for (int u = 1; u + 1 < frame.width; ++u) {
      const std::size_t i = frame.Index(u, v);
      frame.gradient_u[i] =
          0.5f * (frame.intensity[i + 1] - frame.intensity[i - 1]);
      frame.gradient_v[i] = 0.5f * (frame.intensity[i + frame.width] -
                                    frame.intensity[i - frame.width]);
    }
  }
  return frame;
}

std::vector<Pose3d> LoopTrajectory(int num_poses, std::mt19937* rng) {
  std::vector<Pose3d> poses;
  std::normal_distribution<double> jitter(0.0, 0.02);
  for (int k = 0; k < num_poses; ++k) {
    // Cameras on a small loop around the room centre, all looking down into
    // the corner (+x, +y, -z) so every view sees two walls and the floor (a
    // well-constrained point-to-plane problem); the view direction sweeps
    // +-0.3 rad, at most ~1.5 degrees between neighbouring frames.
    const double phase = 2.0 * M_PI * k / std::max(num_poses, 1);
    const double sweep = std::min(0.3, 0.026 * num_poses / (2 * M_PI));
    const double yaw = M_PI / 4 + sweep * std::sin(phase);
    const double pitch = -0.45 + 0.1 * std::cos(phase);
    const Vector3d forward(std::cos(yaw) * std::cos(pitch),
                           std::sin(yaw) * std::cos(pitch), std::sin(pitch));
    const Vector3d up(0.0, 0.0, 1.0);
    const Vector3d right = forward.cross(up).normalized();
    const Vector3d down = forward.cross(right).normalized();
    Matrix3d R;
    R.col(0) = right;
    R.col(1) = down;
    R.col(2) = forward;
    const Vector3d position(0.3 * std::cos(phase) + jitter(*rng),
                            0.3 * std::sin(phase) + jitter(*rng),
                            0.1 * std::sin(2 * phase) + jitter(*rng));
    const Matrix3d tilt =
        QuaternionExp(Vector3d(jitter(*rng), jitter(*rng), jitter(*rng)))
            .toRotationMatrix();
    poses.emplace_back(Matrix3d(tilt * R), position);
  }
  return poses;
}

double MaxPositionError(const std::vector<Pose3d>& a,
                        const std::vector<Pose3d>& b) {
  double error = 0.0;
  for (size_t k = 0; k < a.size(); ++k) {
    error = std::max(error, (a[k].translation() - b[k].translation()).norm());
  }
  return error;
}

double MaxRotationError(const std::vector<Pose3d>& a,
                        const std::vector<Pose3d>& b) {
  double error = 0.0;
  for (size_t k = 0; k < a.size(); ++k) {
    error = std::max(error, RotationAngle(a[k].Inverse() * b[k]));
  }
  return error;
}

}  // namespace testing
}  // namespace bundle
