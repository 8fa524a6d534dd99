#include "libbundle/registration/sampling.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "libbundle/registration/icp.h"
#include "tests/libbundle/registration/icp_test_util.h"

namespace bundle {
namespace {

using testing::FramePair;
using testing::Render;
using testing::TestOptions;
using testing::TranslationError;
constexpr double kDeg = testing::kDeg;

// Smallest / largest eigenvalue of Gelfand's constraint covariance.
double StabilityRatio(const IcpPointCloud& cloud,
                      const std::vector<int>& indices) {
  const Matrix6d C = ConstraintCovariance(cloud.points, cloud.normals, indices);
  Eigen::SelfAdjointEigenSolver<Matrix6d> solver(C);
  return solver.eigenvalues()(0) / solver.eigenvalues()(5);
}

TEST(Sampling, StableSamplingConstrainsGroovedPlane) {
  const Pose3d truth(
      Eigen::Quaterniond(Eigen::AngleAxisd(1.0 * kDeg, Vector3d::UnitZ())),
      Vector3d(0.005, -0.004, 0.002));
  const FramePair frames = Render(testing::GroovedPlane(0.01, 0.01), truth, 1);
  const IcpPointCloud cloud = PointCloudOf(frames.source.levels[0]);
  std::vector<Eigen::Vector2i> pixels;
  const IcpLevel& level = frames.source.levels[0];
  for (int v = 0; v < level.vertices.rows; ++v) {
    for (int u = 0; u < level.vertices.cols; ++u) {
      const cv::Vec3f& p = level.vertices.at<cv::Vec3f>(v, u);
      const cv::Vec3f& n = level.normals.at<cv::Vec3f>(v, u);
      if (std::isfinite(p[0]) && std::isfinite(n[0])) pixels.emplace_back(u, v);
    }
  }
  ASSERT_EQ(pixels.size(), cloud.points.size());

  IcpOptions options = TestOptions(IcpMetric::kPointToPlane);
  options.num_levels = 1;
  options.iterations_per_level = {30};
  options.num_samples = 400;
  options.max_normal_angle_deg = 30.0;
  options.degenerate_eigenvalue_ratio = 1e-6;
  std::map<IcpSampling, double> ratio, error;
  for (IcpSampling sampling :
       {IcpSampling::kUniform, IcpSampling::kStable, IcpSampling::kAll}) {
    options.sampling = sampling;
    const std::vector<int> chosen =
        SelectSamples(cloud.points, cloud.normals, pixels, options);
    if (sampling != IcpSampling::kAll) {
      EXPECT_NEAR(chosen.size(), 400.0, 60.0) << IcpSamplingName(sampling);
    }
    ratio[sampling] = StabilityRatio(cloud, chosen);
    Pose3d estimate = Pose3d::Identity();
    const StatusOr<IcpSummary> summary =
        AlignFrames(frames.source, frames.target, options, &estimate);
    ASSERT_TRUE(summary.ok());
    error[sampling] = TranslationError(estimate, truth);
    std::cout << IcpSamplingName(sampling) << ": ratio " << ratio[sampling]
              << " error " << error[sampling] * 1000 << " mm, "
              << summary->message << "\n";
  }
  // Uniform samples fall on the plane: x, y and the rotation about z are
  // (nearly) free. Stable samples pin all six.
  EXPECT_LT(ratio[IcpSampling::kUniform], 1e-3);
  EXPECT_GT(ratio[IcpSampling::kStable], 5 * ratio[IcpSampling::kAll]);
  EXPECT_GT(ratio[IcpSampling::kStable], 1e-2);
  EXPECT_LT(error[IcpSampling::kStable], 1e-3);
  EXPECT_GT(error[IcpSampling::kUniform], 2e-3);
}

TEST(Sampling, SamplingSelectsRequestedCounts) {
  const FramePair frames = Render(testing::BumpyScene(), Pose3d(), 1, Pose3d(),
                                  testing::TestCamera(160, 120));
  const IcpPointCloud cloud = PointCloudOf(frames.source.levels[0]);
  IcpOptions options;
  options.num_samples = 1000;
  for (IcpSampling sampling : {IcpSampling::kRandom, IcpSampling::kNormalSpace,
                               IcpSampling::kStable, IcpSampling::kUniform}) {
    options.sampling = sampling;
    const std::vector<int> chosen =
        SelectSamples(cloud.points, cloud.normals, {}, options);
    EXPECT_EQ(chosen.size(), 1000u) << IcpSamplingName(sampling);
    EXPECT_TRUE(std::is_sorted(chosen.begin(), chosen.end()));
    EXPECT_EQ(std::adjacent_find(chosen.begin(), chosen.end()), chosen.end());
    // Deterministic.
    EXPECT_EQ(chosen, SelectSamples(cloud.points, cloud.normals, {}, options));
  }
  options.sampling = IcpSampling::kAll;
  EXPECT_EQ(SelectSamples(cloud.points, cloud.normals, {}, options).size(),
            cloud.points.size());
}

// SampleLevel / SampleCloud: the points SelectSamples picks, as samples;
// kAll straight from the maps, with the level's intensity when asked.
TEST(Sampling, SampleLevelAndSampleCloudFollowSelectSamples) {
  const FramePair frames = Render(testing::BumpyScene(), Pose3d(), 1, Pose3d(),
                                  testing::TestCamera(160, 120));
  const IcpLevel& level = frames.source.levels[0];
  const IcpPointCloud cloud = PointCloudOf(level);
  IcpOptions options;
  const std::vector<IcpSample> all = SampleLevel(level, options, true);
  ASSERT_EQ(all.size(), cloud.points.size());
  EXPECT_EQ(all[10].point, cloud.points[10]);
  EXPECT_EQ(all[10].normal, cloud.normals[10]);
  EXPECT_TRUE(std::isfinite(all[10].intensity));
  EXPECT_TRUE(std::isnan(SampleLevel(level, options, false)[10].intensity));
  options.sampling = IcpSampling::kRandom;
  options.num_samples = 500;
  const std::vector<int> chosen =
      SelectSamples(cloud.points, cloud.normals, {}, options);
  const std::vector<IcpSample> from_cloud = SampleCloud(cloud, options);
  ASSERT_EQ(from_cloud.size(), chosen.size());
  for (size_t k = 0; k < chosen.size(); ++k) {
    EXPECT_EQ(from_cloud[k].point, cloud.points[chosen[k]]);
  }
  EXPECT_TRUE(std::isnan(from_cloud[0].intensity));
  // kRandom does not use the pixel grid: the level gives the same points.
  const std::vector<IcpSample> from_level = SampleLevel(level, options, true);
  ASSERT_EQ(from_level.size(), chosen.size());
  EXPECT_EQ(from_level[7].point, from_cloud[7].point);
  EXPECT_TRUE(std::isfinite(from_level[7].intensity));
}

}  // namespace
}  // namespace bundle
