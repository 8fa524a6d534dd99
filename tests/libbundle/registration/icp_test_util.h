// Shared fixtures of the ICP tests: a fixed oblique motion, rendered frame
// pairs and pose errors.
#ifndef TESTS_LIBBUNDLE_REGISTRATION_ICP_TEST_UTIL_H_
#define TESTS_LIBBUNDLE_REGISTRATION_ICP_TEST_UTIL_H_

#include <cmath>
#include <vector>

#include "libbundle/registration/icp.h"
#include "tests/testing/heightfield_scene.h"

namespace bundle {
namespace testing {

constexpr double kDeg = M_PI / 180.0;

// A motion of `angle_deg` about a fixed oblique axis and `translation_m`
// along a fixed direction: target_from_source.
inline Pose3d Motion(double angle_deg, double translation_m) {
  const Vector3d axis = Vector3d(0.3, -0.8, 0.5).normalized();
  const Vector3d dir = Vector3d(0.6, 0.3, -0.74).normalized();
  return Pose3d(Eigen::Quaterniond(Eigen::AngleAxisd(angle_deg * kDeg, axis)),
                translation_m * dir);
}

struct FramePair {
  IcpFrame source;
  IcpFrame target;
};

// Renders the scene from the target camera (world_from_target) and from the
// source camera world_from_target * target_from_source.
inline FramePair Render(const HeightField& scene,
                        const Pose3d& target_from_source, int num_levels,
                        const Pose3d& world_from_target = Pose3d::Identity(),
                        const CameraIntrinsics& camera = TestCamera()) {
  cv::Mat target_depth, target_color, source_depth, source_color;
  RenderHeightField(scene, camera, world_from_target, &target_depth,
                    &target_color);
  RenderHeightField(scene, camera, world_from_target * target_from_source,
                    &source_depth, &source_color);
  FramePair pair;
  pair.source =
      BuildIcpFrame(source_depth, source_color, camera, num_levels).value();
  pair.target =
      BuildIcpFrame(target_depth, target_color, camera, num_levels).value();
  return pair;
}

inline double RotationErrorDeg(const Pose3d& estimate, const Pose3d& truth) {
  return RotationAngle(estimate.Inverse() * truth) / kDeg;
}
inline double TranslationError(const Pose3d& estimate, const Pose3d& truth) {
  return (estimate.Inverse() * truth).translation().norm();
}

inline IcpOptions TestOptions(IcpMetric metric) {
  IcpOptions options;
  options.metric = metric;
  // Point-to-point converges linearly (Besl & McKay): it needs more steps.
  options.iterations_per_level = metric == IcpMetric::kPointToPoint
                                     ? std::vector<int>{100, 40, 40}
                                     : std::vector<int>{20, 20, 20};
  options.max_distance = 0.3;
  options.max_normal_angle_deg = 60.0;
  options.min_rotation_step = 1e-8;
  options.min_translation_step = 1e-8;
  return options;
}

}  // namespace testing
}  // namespace bundle

#endif  // TESTS_LIBBUNDLE_REGISTRATION_ICP_TEST_UTIL_H_
