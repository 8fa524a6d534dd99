#include "libbundle/registration/icp_frame.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/testing/heightfield_scene.h"

namespace bundle {
namespace {

TEST(IcpFrame, BuildIcpFrameChecksInput) {
  const CameraIntrinsics camera = testing::TestCamera();
  cv::Mat depth(camera.height, camera.width, CV_32FC1, cv::Scalar(1.0f));
  EXPECT_FALSE(
      BuildIcpFrame(cv::Mat(10, 10, CV_32FC1), cv::Mat(), camera, 3).ok());
  EXPECT_FALSE(BuildIcpFrame(depth, cv::Mat(10, 10, CV_8UC3), camera, 3).ok());
  EXPECT_FALSE(BuildIcpFrame(depth, cv::Mat(), camera, 0).ok());
  EXPECT_FALSE(BuildIcpFrame(depth, cv::Mat(), camera, 7).ok());  // 240/64
  const StatusOr<IcpFrame> frame = BuildIcpFrame(depth, cv::Mat(), camera, 3);
  ASSERT_TRUE(frame.ok());
  ASSERT_EQ(frame->levels.size(), 3u);
  EXPECT_EQ(frame->levels[2].camera.width, 80);
  EXPECT_EQ(frame->levels[2].vertices.rows, 60);
  EXPECT_FALSE(frame->has_intensity());
  // Centre pixel of a plane at 1 m: vertex (≈0, ≈0, 1), normal -z.
  const cv::Vec3f n = frame->levels[1].normals.at<cv::Vec3f>(60, 80);
  EXPECT_NEAR(n[2], -1.0f, 1e-5);
}

// Colour gives intensity and central-difference gradients (NaN on the
// border); given normals replace level 0's, with misses and pixels without
// depth made NaN; PointCloudOf keeps the valid pixels.
TEST(IcpFrame, IntensityGradientsAndGivenNormals) {
  const CameraIntrinsics camera = testing::TestCamera(160, 120);
  cv::Mat depth(120, 160, CV_32FC1, cv::Scalar(1.0f));
  depth.at<float>(10, 20) = 0.0f;  // no depth
  cv::Mat color(120, 160, CV_8UC3);
  for (int v = 0; v < color.rows; ++v) {
    for (int u = 0; u < color.cols; ++u) {
      color.at<cv::Vec3b>(v, u) = cv::Vec3b::all(u);  // a ramp along u
    }
  }
  cv::Mat normals(120, 160, CV_32FC3, cv::Scalar(0, 0, -1));
  normals.at<cv::Vec3f>(30, 40) = cv::Vec3f(0, 0, 0);  // a ray-cast miss
  const StatusOr<IcpFrame> frame =
      BuildIcpFrame(depth, color, camera, 2, normals);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_TRUE(frame->has_intensity());
  const IcpLevel& level = frame->levels[0];
  EXPECT_NEAR(level.intensity.at<float>(50, 60), 60 / 255.0f, 1e-6);
  EXPECT_NEAR(level.gradient_x.at<float>(50, 60), 1 / 255.0f, 1e-6);
  EXPECT_NEAR(level.gradient_y.at<float>(50, 60), 0.0f, 1e-6);
  EXPECT_TRUE(std::isnan(level.gradient_x.at<float>(0, 60)));
  EXPECT_TRUE(std::isnan(level.gradient_y.at<float>(50, 159)));
  EXPECT_TRUE(std::isnan(level.normals.at<cv::Vec3f>(30, 40)[0]));
  EXPECT_TRUE(std::isnan(level.normals.at<cv::Vec3f>(10, 20)[0]));
  EXPECT_FLOAT_EQ(level.normals.at<cv::Vec3f>(50, 60)[2], -1.0f);
  EXPECT_EQ(PointCloudOf(level).points.size(), 160u * 120u - 2u);
  EXPECT_EQ(frame->levels[1].intensity.cols, 80);
  EXPECT_EQ(frame->levels[1].gradient_x.rows, 60);
}

}  // namespace
}  // namespace bundle
