#include "libbundle/correspondences/correspondence_filter.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "libbundle/correspondences/front_end.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

// A dense cache of a fronto-parallel plane at depth z with a smooth
// intensity pattern (so colour is informative).
DenseFrame PlaneDense(double z) {
  DenseFrame dense;
  dense.width = 80;
  dense.height = 60;
  dense.camera = CameraIntrinsics().Scaled(80, 60);
  const size_t n = 80 * 60;
  dense.depth.assign(n, static_cast<float>(z));
  dense.normals.assign(n, Vector3f(0.0f, 0.0f, -1.0f));
  dense.intensity.resize(n);
  dense.gradient_u.assign(n, 0.0f);
  dense.gradient_v.assign(n, 0.0f);
  for (int v = 0; v < 60; ++v) {
    for (int u = 0; u < 80; ++u) {
      dense.intensity[dense.Index(u, v)] =
          static_cast<float>(0.5 + 0.4 * std::sin(u * 0.3) * std::cos(v * 0.2));
    }
  }
  return dense;
}

// A frame with keypoints at the given points (camera frame).
Frame FrameWithPoints(int id, const std::vector<Vector3d>& points,
                      double plane_z = 2.0) {
  Frame frame;
  frame.id = id;
  for (const Vector3d& p : points) {
    Keypoint kp;
    kp.point_in_cam = p;
    frame.keypoints.push_back(kp);
  }
  frame.dense = PlaneDense(plane_z);
  return frame;
}

std::vector<FeatureMatch> IdentityMatches(int n) {
  std::vector<FeatureMatch> matches;
  for (int k = 0; k < n; ++k) matches.push_back({k, k, 1.0f});
  return matches;
}

TEST(FilterOptions, DefaultsAreBundleFusionsAndValidateNamesTheKey) {
  FilterOptions options;
  EXPECT_EQ(options.kabsch_max_residual, 0.02);
  EXPECT_EQ(options.min_num_matches, 5);
  EXPECT_EQ(options.max_condition_ratio, 100.0);
  EXPECT_EQ(options.min_surface_area, 0.032);
  EXPECT_EQ(options.dense_max_distance, 0.15);
  EXPECT_EQ(options.dense_min_normal_dot, 0.97);
  EXPECT_EQ(options.dense_max_color_diff, 0.1);
  EXPECT_EQ(options.dense_max_free_space_fraction, 0.1);
  std::string error;
  EXPECT_TRUE(options.Validate(&error));
  options.kabsch_max_residual = -1;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "kabsch_max_residual = -1; must be > 0");
  options.kabsch_max_residual = 0.02;
  options.dense_max_free_space_fraction = 1.5;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "dense_max_free_space_fraction = 1.5; must be in [0, 1]");
  FrontEndOptions front_end;
  front_end.matching.max_num_matches = 0;
  EXPECT_FALSE(front_end.Validate(&error));
  EXPECT_EQ(error, "matching.max_num_matches = 0; must be > 0");
  // The front end names each child's keys under the child's config section.
  front_end = FrontEndOptions();
  front_end.filters.kabsch_max_residual = -1;
  EXPECT_FALSE(front_end.Validate(&error));
  EXPECT_EQ(error, "filters.kabsch_max_residual = -1; must be > 0");
  front_end = FrontEndOptions();
  front_end.features.max_num_features = 0;
  EXPECT_FALSE(front_end.Validate(&error));
  EXPECT_EQ(error, "features.max_num_features = 0; must be > 0");
  front_end = FrontEndOptions();
  front_end.frames.dense.width = 0;
  EXPECT_FALSE(front_end.Validate(&error));
  EXPECT_EQ(error, "frames.dense.width = 0; must be >= 3");
  front_end = FrontEndOptions();
  front_end.frames.depth.bilateral_radius = 40;
  EXPECT_FALSE(front_end.Validate(&error));
  EXPECT_EQ(error, "frames.depth.bilateral_radius = 40; must be in [1, 32]");
  front_end = FrontEndOptions();
  front_end.frames.depth_timing.max_offset_s = -1.0;
  EXPECT_FALSE(front_end.Validate(&error));
  EXPECT_EQ(error,
            "frames.depth_timing.max_offset_s = -1; must be > 0 and finite");
}

TEST(KabschRansac, RecoversThePoseDespiteOutliers) {
  std::mt19937 rng(5);
  const Pose3d truth = testing::RandomPose(&rng, 0.5, 0.5);
  std::vector<Vector3d> points_i;
  std::vector<Vector3d> points_j;
  std::normal_distribution<double> noise(0.0, 0.002);
  for (int k = 0; k < 100; ++k) {
    const Vector3d pj = testing::RandomVector(&rng, 1.0) + Vector3d(0, 0, 2);
    Vector3d pi = truth * pj + Vector3d(noise(rng), noise(rng), noise(rng));
    if (k % 5 < 2) pi = testing::RandomVector(&rng, 1.0);  // 40% outliers
    points_i.push_back(pi);
    points_j.push_back(pj);
  }
  FilterOptions options;
  Pose3d estimate;
  double max_residual = 0.0;
  int iterations = 0;
  const std::vector<int> kept = KabschRansac(
      points_i, points_j, options, 42, &estimate, &max_residual, &iterations);
  EXPECT_GE(kept.size(), 58u);
  EXPECT_LE(kept.size(), 60u);
  for (const int k : kept) EXPECT_GE(k % 5, 2);
  EXPECT_LT(max_residual, options.kabsch_max_residual);
  EXPECT_LT((estimate.translation() - truth.translation()).norm(), 0.005);
  EXPECT_LT(RotationAngle(estimate.Inverse() * truth), 0.005);
  EXPECT_LT(iterations, options.ransac_max_iterations);  // adaptive stop
  // Same seed, same answer.
  Pose3d again;
  double r2;
  int it2;
  EXPECT_EQ(KabschRansac(points_i, points_j, options, 42, &again, &r2, &it2),
            kept);
  EXPECT_EQ(it2, iterations);
}

TEST(KabschRansac, NothingConsistentGivesNothing) {
  std::mt19937 rng(9);
  std::vector<Vector3d> points_i;
  std::vector<Vector3d> points_j;
  for (int k = 0; k < 30; ++k) {
    points_i.push_back(testing::RandomVector(&rng, 1.0));
    points_j.push_back(testing::RandomVector(&rng, 1.0));
  }
  Pose3d estimate;
  double max_residual;
  int iterations;
  const std::vector<int> kept =
      KabschRansac(points_i, points_j, FilterOptions(), 1, &estimate,
                   &max_residual, &iterations);
  EXPECT_LT(kept.size(), 5u);
}

TEST(Geometry, ConditionRatioAndPrincipalPlaneArea) {
  std::vector<Vector3d> line;
  for (int k = 0; k < 10; ++k) line.push_back(Vector3d(k * 0.1, 0, 1));
  EXPECT_TRUE(std::isinf(ConditionRatio(line)));
  EXPECT_NEAR(PrincipalPlaneArea(line), 0.0, 1e-12);
  // A 0.5 x 0.4 m grid, tilted: area 0.2 m^2, well conditioned.
  const Pose3d tilt(Eigen::Quaterniond(
                        Eigen::AngleAxisd(0.7, Vector3d(1, 1, 0).normalized())),
                    Vector3d(0.1, 0.2, 2.0));
  std::vector<Vector3d> grid;
  for (int a = 0; a <= 5; ++a) {
    for (int b = 0; b <= 4; ++b)
      grid.push_back(tilt * Vector3d(a * 0.1, b * 0.1, 0));
  }
  EXPECT_NEAR(PrincipalPlaneArea(grid), 0.2, 1e-9);
  EXPECT_LT(ConditionRatio(grid), 2.0);
}

TEST(VerifyDense, ConsistentAndInconsistentTransforms) {
  const DenseFrame a = PlaneDense(2.0);
  FilterOptions options;
  const DenseVerification same = VerifyDense(a, a, Pose3d(), options);
  EXPECT_EQ(same.num_valid, 80 * 60);
  EXPECT_EQ(same.num_consistent, same.num_valid);
  EXPECT_NEAR(same.rms_distance, 0.0, 1e-6);
  // Moving the plane 0.3 m away: no pixel within 0.15 m.
  const DenseVerification far = VerifyDense(
      a, a, Pose3d(Eigen::Quaterniond::Identity(), Vector3d(0, 0, 0.3)),
      options);
  EXPECT_EQ(far.num_consistent, 0);
  // Rotated 20 degrees about the optical axis: the normals still agree but
  // the intensity pattern does not.
  const DenseVerification rotated = VerifyDense(
      a, a,
      Pose3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.35, Vector3d::UnitZ())),
             Vector3d::Zero()),
      options);
  EXPECT_LT(rotated.valid_fraction, 0.5);
}

TEST(VerifyDense, CountsPointsInFrontOfTheObservedSurface) {
  const DenseFrame plane = PlaneDense(2.0);
  FilterOptions options;
  const DenseVerification same = VerifyDense(plane, plane, Pose3d(), options);
  EXPECT_EQ(same.num_projected, 80 * 60);
  EXPECT_EQ(same.num_free_space, 0);
  EXPECT_EQ(same.free_space_fraction, 0.0);
  // Moved 0.3 m towards the target camera: the target saw the plane at 2 m,
  // so every projected point lies in space it saw through.
  const Pose3d closer(Eigen::Quaterniond::Identity(), Vector3d(0, 0, -0.3));
  const DenseVerification in_front = VerifyDense(plane, plane, closer, options);
  EXPECT_GT(in_front.num_projected, 0);
  EXPECT_EQ(in_front.num_free_space, in_front.num_projected);
  EXPECT_EQ(in_front.free_space_fraction, 1.0);
  // Moved 0.3 m away: behind the observed surface, i.e. occluded, allowed.
  const Pose3d farther(Eigen::Quaterniond::Identity(), Vector3d(0, 0, 0.3));
  const DenseVerification behind = VerifyDense(plane, plane, farther, options);
  EXPECT_EQ(behind.num_free_space, 0);
  EXPECT_EQ(behind.num_consistent, 0);
  // Within dense_max_distance in front is noise, not free space.
  const Pose3d near(Eigen::Quaterniond::Identity(), Vector3d(0, 0, -0.1));
  EXPECT_EQ(VerifyDense(plane, plane, near, options).num_free_space, 0);
}

TEST(FilterMatches, RejectsATransformThatContradictsVisibility) {
  // Correspondences on a plane at 2 m in frame j, matched to the same
  // points 0.4 m closer in frame i (a consistent rigid motion), but frame
  // i's dense cache shows its plane at 2.5 m: under the Kabsch motion frame
  // j's surface would float in front of what camera i saw.
  std::vector<Vector3d> points_j;
  for (int k = 0; k < 30; ++k) {
    points_j.emplace_back(-0.6 + 0.04 * k, 0.3 * std::sin(k), 2.0);
  }
  std::vector<Vector3d> points_i = points_j;
  for (Vector3d& p : points_i) p.z() -= 0.4;
  const Frame frame_i = FrameWithPoints(0, points_i, /*plane_z=*/2.5);
  const Frame frame_j = FrameWithPoints(1, points_j, /*plane_z=*/2.0);
  FilterOptions options;
  options.dense_min_valid_fraction = 0.0;
  options.dense_max_error = 1.0;
  const PairCorrespondences rejected =
      FilterMatches(frame_i, frame_j, IdentityMatches(30), options);
  EXPECT_FALSE(rejected.accepted);
  EXPECT_EQ(rejected.stage, FilterStage::kDenseVerify);
  EXPECT_NE(rejected.reason.find("in front of the surface"), std::string::npos)
      << rejected.reason;
  EXPECT_GT(rejected.dense.free_space_fraction, 0.9);
  options.dense_max_free_space_fraction = 1.0;
  EXPECT_TRUE(
      FilterMatches(frame_i, frame_j, IdentityMatches(30), options).accepted);
}

TEST(FilterMatches, RejectsEachStageWithAReason) {
  FilterOptions options;
  // Too few raw matches.
  {
    const Frame f = FrameWithPoints(0, {Vector3d(0, 0, 2), Vector3d(1, 0, 2)});
    const PairCorrespondences r =
        FilterMatches(f, f, IdentityMatches(2), options);
    EXPECT_FALSE(r.accepted);
    EXPECT_EQ(r.stage, FilterStage::kMatching);
    EXPECT_NE(r.reason.find("2 raw matches"), std::string::npos) << r.reason;
  }
  // Collinear: degenerate.
  {
    std::vector<Vector3d> line;
    for (int k = 0; k < 20; ++k)
      line.push_back(Vector3d(-0.5 + 0.05 * k, 0, 2));
    const Frame f = FrameWithPoints(0, line);
    const PairCorrespondences r =
        FilterMatches(f, f, IdentityMatches(20), options);
    EXPECT_FALSE(r.accepted);
    EXPECT_EQ(r.counts.raw, 20);
    EXPECT_TRUE(r.stage == FilterStage::kDegenerate ||
                r.stage == FilterStage::kKabsch)
        << FilterStageName(r.stage);
  }
  // A 10 x 10 cm patch: too small an area.
  {
    std::vector<Vector3d> patch;
    for (int a = 0; a < 5; ++a) {
      for (int b = 0; b < 5; ++b) {
        patch.push_back(Vector3d(a * 0.025, b * 0.025, 2.0));
      }
    }
    const Frame f = FrameWithPoints(0, patch);
    const PairCorrespondences r =
        FilterMatches(f, f, IdentityMatches(25), options);
    EXPECT_FALSE(r.accepted);
    EXPECT_EQ(r.stage, FilterStage::kSurfaceArea);
    EXPECT_EQ(r.counts.degenerate, 25);
    EXPECT_EQ(r.counts.surface_area, 0);
    EXPECT_NEAR(r.surface_area_i, 0.01, 1e-9);
  }
  // A wide grid on the plane, but the dense caches disagree (the second
  // frame's plane is 0.5 m farther): rejected by dense verification.
  std::vector<Vector3d> grid;
  for (int a = 0; a < 6; ++a) {
    for (int b = 0; b < 5; ++b) {
      grid.push_back(Vector3d(-0.5 + a * 0.2, -0.4 + b * 0.2, 2.0));
    }
  }
  {
    const Frame fi = FrameWithPoints(0, grid, 2.0);
    const Frame fj = FrameWithPoints(1, grid, 2.5);
    const PairCorrespondences r =
        FilterMatches(fi, fj, IdentityMatches(30), options);
    EXPECT_FALSE(r.accepted);
    EXPECT_EQ(r.stage, FilterStage::kDenseVerify);
    EXPECT_EQ(r.counts.surface_area, 30);
    EXPECT_EQ(r.counts.dense_verify, 0);
    EXPECT_TRUE(r.correspondences.empty());
  }
  // Consistent in every respect: accepted, identity pose.
  {
    const Frame fi = FrameWithPoints(0, grid, 2.0);
    const Frame fj = FrameWithPoints(1, grid, 2.0);
    const PairCorrespondences r =
        FilterMatches(fi, fj, IdentityMatches(30), options);
    EXPECT_TRUE(r.accepted) << r.reason;
    EXPECT_EQ(r.stage, FilterStage::kAccepted);
    EXPECT_EQ(r.counts.dense_verify, 30);
    EXPECT_EQ(r.correspondences.size(), 30u);
    EXPECT_LT(r.cam_i_from_cam_j.translation().norm(), 1e-9);
    for (const bool accepted : r.raw_accepted) EXPECT_TRUE(accepted);
  }
}

TEST(PairSelection, ChunkAndEarlierFrames) {
  const std::vector<FramePair> chunk = ChunkPairs(10, 13);
  const std::vector<FramePair> expected = {{10, 11}, {10, 12}, {10, 13},
                                           {11, 12}, {11, 13}, {12, 13}};
  EXPECT_EQ(chunk, expected);
  EXPECT_EQ(ChunkPairs(11, 21).size(), 55u);  // BundleFusion chunk of 11
  EXPECT_TRUE(ChunkPairs(3, 3).empty());
  const std::vector<FramePair> earlier = PairsToEarlier(20, {0, 10});
  const std::vector<FramePair> expected_earlier = {{0, 20}, {10, 20}};
  EXPECT_EQ(earlier, expected_earlier);
}

}  // namespace
}  // namespace bundle
