#include "libbundle/registration/association.h"

#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/heightfield_scene.h"

namespace bundle {
namespace {

// A fronto-parallel plane at 1 m, 160x120, with a grey ramp along u.
IcpFrame PlaneFrame() {
  const CameraIntrinsics camera = testing::TestCamera(160, 120);
  cv::Mat depth(120, 160, CV_32FC1, cv::Scalar(1.0f));
  cv::Mat color(120, 160, CV_8UC3);
  for (int v = 0; v < color.rows; ++v) {
    for (int u = 0; u < color.cols; ++u) {
      color.at<cv::Vec3b>(v, u) = cv::Vec3b::all(u);
    }
  }
  return BuildIcpFrame(depth, color, camera, 1).value();
}

Vector3d VertexAt(const IcpLevel& level, int u, int v) {
  const cv::Vec3f& p = level.vertices.at<cv::Vec3f>(v, u);
  return Vector3d(p[0], p[1], p[2]);
}

TEST(ProjectiveTarget, TakesTheNearestPixelInsideTheBorder) {
  const IcpFrame frame = PlaneFrame();
  const IcpLevel& level = frame.levels[0];
  const ProjectiveTarget target(level, 2);
  EXPECT_EQ(target.AsProjective(), &target);
  Vector3d q, n_q;
  // A point 0.3 pixel right of pixel (50, 40) and 5 cm in front of the
  // plane projects to that pixel.
  const Vector3d p =
      0.95 * (VertexAt(level, 50, 40) + Vector3d(0.3 / level.camera.fx, 0, 0));
  ASSERT_TRUE(target.Find(p, &q, &n_q));
  EXPECT_EQ(q, VertexAt(level, 50, 40));
  EXPECT_NEAR(n_q.z(), -1.0, 1e-6);
  // Within 2 pixels of the border, behind the camera, outside the image.
  EXPECT_FALSE(target.Find(VertexAt(level, 1, 40), &q, &n_q));
  EXPECT_FALSE(target.Find(VertexAt(level, 50, 118), &q, &n_q));
  EXPECT_TRUE(
      ProjectiveTarget(level, 0).Find(VertexAt(level, 1, 40), &q, &n_q));
  EXPECT_FALSE(target.Find(Vector3d(0, 0, -1), &q, &n_q));
  EXPECT_FALSE(target.Find(Vector3d(5, 0, 1), &q, &n_q));
}

TEST(ProjectiveTarget, IntensityAndItsDerivative) {
  const IcpFrame frame = PlaneFrame();
  const IcpLevel& level = frame.levels[0];
  const ProjectiveTarget target(level, 0);
  double value;
  Vector3d d_dpoint;
  ASSERT_TRUE(target.Intensity(VertexAt(level, 60, 50), &value, &d_dpoint));
  EXPECT_NEAR(value, 60 / 255.0, 1e-6);
  // Gradient 1/255 per pixel along u: d I / d x = gx fx / z at z = 1.
  EXPECT_NEAR(d_dpoint.x(), level.camera.fx / 255.0, 1e-4);
  EXPECT_NEAR(d_dpoint.y(), 0.0, 1e-6);
  // The last column has no gradient (the border).
  EXPECT_FALSE(target.Intensity(VertexAt(level, 159, 50), &value, &d_dpoint));
}

TEST(NearestNeighborTarget, FindsTheClosestPoint) {
  IcpPointCloud cloud;
  cloud.points = {Vector3d(0, 0, 1), Vector3d(0.1, 0, 1), Vector3d(0, 0.1, 1)};
  cloud.normals = {-Vector3d::UnitZ(), -Vector3d::UnitX(), -Vector3d::UnitY()};
  const NearestNeighborTarget target(cloud);
  EXPECT_EQ(target.AsProjective(), nullptr);
  Vector3d q, n_q;
  ASSERT_TRUE(target.Find(Vector3d(0.07, 0.01, 1.02), &q, &n_q));
  EXPECT_EQ(q, cloud.points[1]);
  EXPECT_EQ(n_q, cloud.normals[1]);
  double value;
  EXPECT_FALSE(target.Intensity(q, &value, &n_q));
}

IcpSample SampleAt(const Vector3d& point, const Vector3d& normal) {
  IcpSample s;
  s.point = point;
  s.normal = normal;
  return s;
}

// Each rejection test of IcpOptions drops exactly the pairs it names.
TEST(Associator, RejectsByDistanceAngleColourAndMedian) {
  IcpPointCloud cloud;
  for (int i = 0; i < 5; ++i) {
    cloud.points.push_back(Vector3d(0.1 * i, 0, 1));
    cloud.normals.push_back(-Vector3d::UnitZ());
  }
  const NearestNeighborTarget target(cloud);
  std::vector<IcpSample> samples;
  for (int i = 0; i < 5; ++i) {
    samples.push_back(
        SampleAt(cloud.points[i] + Vector3d(0, 0, -0.01), -Vector3d::UnitZ()));
  }
  samples[3].point.z() = 0.96;                           // 4 cm off
  samples[4].normal = Vector3d(-1, 0, -1).normalized();  // 45 degrees off
  IcpOptions options;
  options.max_distance = 0.1;
  options.max_normal_angle_deg = 30;
  std::vector<IcpPair> pairs;
  // A translation of the samples by 1 cm puts them back on the cloud's
  // plane, the outlier at 3 cm.
  const Pose3d shift(Eigen::Quaterniond::Identity(), Vector3d(0, 0, 0.01));
  {
    Associator associator(options);
    EXPECT_EQ(associator.Associate(samples, target, shift, &pairs), 4);
    ASSERT_EQ(pairs.size(), 5u);
    EXPECT_TRUE(pairs[3].valid);
    EXPECT_FALSE(pairs[4].valid);  // the normals disagree
    EXPECT_NEAR(pairs[3].distance, 0.03, 1e-12);
    EXPECT_EQ(pairs[0].q, cloud.points[0]);
    EXPECT_EQ(pairs[0].source_point, samples[0].point);
    EXPECT_FALSE(pairs[0].has_color);
  }
  options.max_distance = 0.02;
  {
    Associator associator(options);
    EXPECT_EQ(associator.Associate(samples, target, shift, &pairs), 3);
    EXPECT_FALSE(pairs[3].valid);
  }
  // Median rejection: with three pairs 2 mm off the median distance is 2 mm;
  // three times it drops the 3 cm pair. 180 degrees keeps the tilted normal.
  options.max_distance = 0.1;
  options.max_normal_angle_deg = 180;
  samples[1].point.z() += 0.002;
  samples[2].point.z() += 0.002;
  samples[4].point.z() += 0.002;
  options.median_rejection_factor = 3;
  {
    Associator associator(options);
    EXPECT_EQ(associator.Associate(samples, target, shift, &pairs), 4);
    EXPECT_FALSE(pairs[3].valid);
    EXPECT_TRUE(pairs[4].valid);
  }
}

TEST(Associator, ColourDifferenceAndResidual) {
  const IcpFrame frame = PlaneFrame();
  const IcpLevel& level = frame.levels[0];
  const ProjectiveTarget target(level, 0);
  IcpSample sample = SampleAt(VertexAt(level, 60, 50), -Vector3d::UnitZ());
  sample.intensity = 60 / 255.0 + 0.2;
  IcpOptions options;
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const Vector3d t = Vector3d::Zero();
  IcpPair pair;
  // No colour term, no colour check: the pair carries no colour.
  EXPECT_TRUE(Associator(options).Match(sample, target, R, t, &pair));
  EXPECT_FALSE(pair.has_color);
  // The colour term: the residual I_target - I_source.
  options.color_weight = 0.01;
  EXPECT_TRUE(Associator(options).Match(sample, target, R, t, &pair));
  EXPECT_TRUE(pair.has_color);
  EXPECT_NEAR(pair.color_residual, -0.2, 1e-6);
  // The colour check rejects an intensity 0.2 off.
  options.max_color_difference = 0.1;
  EXPECT_FALSE(Associator(options).Match(sample, target, R, t, &pair));
  EXPECT_FALSE(pair.valid);
  // Through the base class: the same pair as the inlined type.
  options.max_color_difference = 1.0;
  const Associator associator(options);
  IcpPair direct, through_base;
  EXPECT_TRUE(associator.Match(sample, target, R, t, &direct));
  const IcpTarget& base = target;
  EXPECT_TRUE(associator.Match(sample, base, R, t, &through_base));
  EXPECT_EQ(through_base.q, direct.q);
  EXPECT_EQ(through_base.color_residual, direct.color_residual);
}

}  // namespace
}  // namespace bundle
