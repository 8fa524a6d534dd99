#include "tests/testing/synthetic_bundle.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "tests/testing/dense_room.h"

namespace bundle {
namespace testing {

SyntheticBundle MakeSyntheticBundle(const SyntheticBundleOptions& options) {
  std::mt19937 rng(options.seed);
  SyntheticBundle out;
  out.truth = LoopTrajectory(options.num_poses, &rng);
  const int n = options.num_poses;
  std::vector<Pose3d> initial = out.truth;
  std::normal_distribution<double> rot(0.0, options.init_rotation_noise);
  std::normal_distribution<double> trans(0.0, options.init_translation_noise);
  for (int k = 1; k < n; ++k) {
    Vector6d xi;
    xi << rot(rng), rot(rng), rot(rng), trans(rng), trans(rng), trans(rng);
    initial[k] =
        Pose3d(QuaternionExp(Vector3d(xi.head<3>())) * out.truth[k].rotation(),
               out.truth[k].translation() + xi.tail<3>());
  }
  out.problem = BundleProblem(initial);
  std::vector<std::pair<int, int>> pairs;
  for (int k = 0; k + 1 < n; ++k) pairs.emplace_back(k, k + 1);
  for (int k = 0; k + 2 < n; ++k) pairs.emplace_back(k, k + 2);
  std::uniform_int_distribution<int> any(0, n - 1);
  const int loops = static_cast<int>(options.loop_pairs_per_pose * n);
  for (int l = 0; l < loops && n > 3; ++l) {
    int a = any(rng);
    int b = any(rng);
    if (std::abs(a - b) < 3) continue;
    pairs.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::normal_distribution<double> noise(0.0, options.noise);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> depth(1.0, 3.0);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  for (const auto& [i, j] : pairs) {
    for (int p = 0; p < options.points_per_pair; ++p) {
      const double z = depth(rng);
      const Vector3d point_in_i(0.7 * z * unit(rng), 0.5 * z * unit(rng), z);
      const Vector3d world = out.truth[i] * point_in_i;
      SparseCorrespondence c;
      c.frame_i = i;
      c.frame_j = j;
      c.point_in_cam_i =
          point_in_i + Vector3d(noise(rng), noise(rng), noise(rng));
      c.point_in_cam_j = out.truth[j].Inverse() * world +
                         Vector3d(noise(rng), noise(rng), noise(rng));
      if (coin(rng) < options.outlier_fraction) {
        Vector3d offset(unit(rng), unit(rng), unit(rng));
        while (offset.norm() < 1e-3)
          offset = Vector3d(unit(rng), unit(rng), unit(rng));
        c.point_in_cam_j += options.outlier_offset * offset.normalized();
      }
      out.problem.sparse().push_back(c);
    }
  }
  if (options.dense) {
    const CameraIntrinsics camera =
        DenseCamera(options.dense_width, options.dense_height);
    for (int k = 0; k < n; ++k) {
      out.problem.dense_frames().push_back(RenderRoom(out.truth[k], camera));
    }
    for (int k = 0; k + 1 < n; ++k) {
      out.problem.dense_pairs().push_back({k, k + 1});
      out.problem.dense_pairs().push_back({k + 1, k});
    }
  }
  return out;
}

}  // namespace testing
}  // namespace bundle
