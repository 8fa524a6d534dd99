#include "libbundle/registration/icp_frame.h"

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

}  // namespace
}  // namespace bundle
