#include "libbundle/registration/icp.h"

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/libbundle/registration/icp_test_util.h"

namespace bundle {
namespace {

using testing::FramePair;
using testing::Motion;
using testing::Render;
using testing::RotationErrorDeg;
using testing::TestOptions;
using testing::TranslationError;
constexpr double kDeg = testing::kDeg;

TEST(Icp, NearestNeighborAssociationOnPointClouds) {
  const Pose3d truth = Motion(3.0, 0.03);
  const FramePair frames = Render(testing::BumpyScene(), truth, 1);
  const IcpPointCloud source = PointCloudOf(frames.source.levels[0]);
  const IcpPointCloud target = PointCloudOf(frames.target.levels[0]);
  for (IcpMetric metric : {IcpMetric::kPointToPlane, IcpMetric::kSymmetric}) {
    IcpOptions options = TestOptions(metric);
    options.sampling = IcpSampling::kRandom;
    options.num_samples = 3000;
    Pose3d estimate = Pose3d::Identity();
    const StatusOr<IcpSummary> summary =
        AlignPointClouds(source, target, options, &estimate);
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    EXPECT_TRUE(summary->usable()) << summary->message;
    EXPECT_LT(TranslationError(estimate, truth), 1e-3) << summary->message;
    EXPECT_LT(RotationErrorDeg(estimate, truth), 0.05) << summary->message;
  }
}

// Iterations until the step thresholds stop a single-level alignment.
int IterationsToConverge(IcpMetric metric, IcpAssociation association,
                         const FramePair& frames, const Pose3d& truth,
                         double* error) {
  IcpOptions options = TestOptions(metric);
  options.num_levels = 1;
  options.iterations_per_level = {200};
  options.association = association;
  options.min_rotation_step = 1e-7;
  options.min_translation_step = 1e-7;
  if (association == IcpAssociation::kNearestNeighbor) {
    options.sampling = IcpSampling::kRandom;
    options.num_samples = 3000;
  }
  Pose3d estimate = Pose3d::Identity();
  const StatusOr<IcpSummary> summary =
      AlignFrames(frames.source, frames.target, options, &estimate);
  EXPECT_TRUE(summary.ok());
  EXPECT_EQ(summary->termination, IcpTermination::kConverged)
      << summary->message;
  *error = TranslationError(estimate, truth);
  std::cout << IcpMetricName(metric) << " " << IcpAssociationName(association)
            << ": " << summary->message << ", error " << *error * 1000
            << " mm\n";
  return summary->total_iterations;
}

TEST(Icp, SymmetricConvergesFasterThanPointToPlaneOnCurvedScene) {
  const Pose3d truth = Motion(6.0, 0.05);
  const FramePair frames = Render(testing::CurvedScene(), truth, 1);
  // Projective association (the default; with nearest neighbours on this
  // scene both take the same count).
  for (IcpAssociation association : {IcpAssociation::kProjective}) {
    double plane_error, symmetric_error;
    const int plane = IterationsToConverge(
        IcpMetric::kPointToPlane, association, frames, truth, &plane_error);
    const int symmetric = IterationsToConverge(
        IcpMetric::kSymmetric, association, frames, truth, &symmetric_error);
    EXPECT_LT(symmetric, plane) << IcpAssociationName(association);
    EXPECT_LT(symmetric_error, 1e-3);
  }
}

TEST(Icp, FusedNormalEquationsMatchStoredPairs) {
  // Without median rejection point-to-plane and symmetric sum their normal
  // equations while associating (symmetric rows about the origin, moved to
  // the centroid afterwards); a median factor that rejects nothing takes the
  // stored-pairs path. Both must give the same poses and summaries.
  // Geometry only on the curved scene; with the colour term on a textured
  // plane moving in its plane.
  const Pose3d curved_truth = Motion(6.0, 0.05);
  const FramePair curved = Render(testing::CurvedScene(), curved_truth, 3);
  const Pose3d plane_truth(
      Eigen::Quaterniond(Eigen::AngleAxisd(1.5 * kDeg, Vector3d::UnitZ())),
      Vector3d(0.02, -0.015, 0.0));
  const FramePair plane = Render(testing::TexturedPlane(), plane_truth, 3);
  for (IcpMetric metric : {IcpMetric::kPointToPlane, IcpMetric::kSymmetric}) {
    for (double color_weight : {0.0, 0.01}) {
      const FramePair& frames = color_weight > 0 ? plane : curved;
      const Pose3d& truth = color_weight > 0 ? plane_truth : curved_truth;
      IcpOptions fused = TestOptions(metric);
      fused.color_weight = color_weight;
      IcpOptions stored = fused;
      stored.median_rejection_factor = 1e9;
      Pose3d a = Pose3d::Identity();
      Pose3d b = Pose3d::Identity();
      const StatusOr<IcpSummary> sa =
          AlignFrames(frames.source, frames.target, fused, &a);
      const StatusOr<IcpSummary> sb =
          AlignFrames(frames.source, frames.target, stored, &b);
      ASSERT_TRUE(sa.ok()) << sa.status().ToString();
      ASSERT_TRUE(sb.ok()) << sb.status().ToString();
      EXPECT_EQ(sa->total_iterations, sb->total_iterations)
          << IcpMetricName(metric);
      EXPECT_EQ(sa->num_inliers, sb->num_inliers);
      EXPECT_NEAR(sa->final_rms, sb->final_rms, 1e-12);
      EXPECT_LT((a.translation() - b.translation()).norm(), 1e-9)
          << IcpMetricName(metric) << " colour " << color_weight;
      EXPECT_LT(RotationAngle(a.Inverse() * b), 1e-9);
      EXPECT_LT(TranslationError(a, truth), 1e-3);
    }
  }
}

TEST(Icp, ColorTermPinsMotionOnTexturedPlane) {
  // In-plane motion of a textured plane: geometry cannot see it.
  const Pose3d truth(
      Eigen::Quaterniond(Eigen::AngleAxisd(1.5 * kDeg, Vector3d::UnitZ())),
      Vector3d(0.02, -0.015, 0.0));
  const FramePair frames = Render(testing::TexturedPlane(), truth, 3);
  for (IcpMetric metric : {IcpMetric::kPointToPlane, IcpMetric::kSymmetric}) {
    IcpOptions options = TestOptions(metric);
    options.degenerate_eigenvalue_ratio = 1e-6;
    Pose3d geometric = Pose3d::Identity();
    ASSERT_TRUE(
        AlignFrames(frames.source, frames.target, options, &geometric).ok());
    options.color_weight = 0.01;
    Pose3d colored = Pose3d::Identity();
    const StatusOr<IcpSummary> summary =
        AlignFrames(frames.source, frames.target, options, &colored);
    ASSERT_TRUE(summary.ok());
    std::cout << IcpMetricName(metric) << ": geometric "
              << TranslationError(geometric, truth) * 1000 << " mm, colour "
              << TranslationError(colored, truth) * 1000 << " mm "
              << RotationErrorDeg(colored, truth) << " deg\n";
    EXPECT_GT(TranslationError(geometric, truth), 0.01);
    EXPECT_LT(TranslationError(colored, truth), 1e-3) << summary->message;
    EXPECT_LT(RotationErrorDeg(colored, truth), 0.05) << summary->message;
  }
}

TEST(Icp, RejectionAndFailures) {
  const Pose3d truth = Motion(2.0, 0.02);
  const FramePair frames = Render(testing::BumpyScene(), truth, 3);
  IcpOptions options = TestOptions(IcpMetric::kPointToPlane);
  // Median rejection and colour compatibility still converge.
  options.median_rejection_factor = 3.0;
  options.max_color_difference = 0.2;
  Pose3d estimate = Pose3d::Identity();
  StatusOr<IcpSummary> summary =
      AlignFrames(frames.source, frames.target, options, &estimate);
  ASSERT_TRUE(summary.ok());
  EXPECT_LT(TranslationError(estimate, truth), 1e-3) << summary->message;
  // A distance gate nothing passes fails and leaves the pose alone.
  options = TestOptions(IcpMetric::kPointToPlane);
  options.max_distance = 1e-5;
  estimate = Pose3d::Identity();
  summary = AlignFrames(frames.source, frames.target, options, &estimate);
  ASSERT_TRUE(summary.ok());
  EXPECT_EQ(summary->termination, IcpTermination::kTooFewInliers);
  EXPECT_FALSE(summary->usable());
  EXPECT_NE(summary->message.find("icp.min_inliers = 100"), std::string::npos)
      << summary->message;
  EXPECT_EQ(estimate.translation(), Vector3d::Zero());
  // Wrong number of levels and a colour term without colour are errors.
  options = TestOptions(IcpMetric::kPointToPlane);
  options.num_levels = 1;
  options.iterations_per_level = {5};
  EXPECT_FALSE(
      AlignFrames(frames.source, frames.target, options, &estimate).ok());
  const FramePair gray = Render(testing::CurvedScene(), truth, 3, Pose3d(),
                                testing::TestCamera(160, 120));
  options = TestOptions(IcpMetric::kPointToPlane);
  options.color_weight = 0.01;
  EXPECT_FALSE(AlignFrames(gray.source, gray.target, options, &estimate).ok());
}

}  // namespace
}  // namespace bundle
