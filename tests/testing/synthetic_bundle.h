// Test fixture: synthetic bundling problems with known poses on the dense
// room's camera loop (dense_room.h), noisy sparse correspondences with
// outliers and optional dense frames.
#ifndef TESTS_TESTING_SYNTHETIC_BUNDLE_H_
#define TESTS_TESTING_SYNTHETIC_BUNDLE_H_

#include <vector>

#include "libbundle/bundling/problem/bundle_problem.h"
#include "libbundle/geometry/pose.h"
#include "tests/testing/dense_room.h"

namespace bundle {
namespace testing {

struct SyntheticBundleOptions {
  int num_poses = 20;
  int points_per_pair = 20;
  // Extra random non-neighbour pairs (loop closures) per pose.
  double loop_pairs_per_pose = 0.2;
  double noise = 0.001;  // metres, std of each keypoint coordinate
  double outlier_fraction = 0.0;
  double outlier_offset = 0.3;  // metres, size of an outlier's error
  bool dense = false;           // render 80x60 frames, neighbour pairs
  int dense_width = 80;
  int dense_height = 60;
  double init_rotation_noise = 0.02;     // rad, std per axis
  double init_translation_noise = 0.02;  // m, std per axis
  unsigned seed = 1;
};

struct SyntheticBundle {
  std::vector<Pose3d> truth;
  BundleProblem problem;  // initial poses perturbed, pose 0 exact + constant
};

// True loop poses, noisy sparse correspondences (with outliers), optional
// dense frames rendered at the true poses.
SyntheticBundle MakeSyntheticBundle(const SyntheticBundleOptions& options);

}  // namespace testing
}  // namespace bundle

#endif  // TESTS_TESTING_SYNTHETIC_BUNDLE_H_
