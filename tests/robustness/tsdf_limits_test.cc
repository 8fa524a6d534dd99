// The TSDF stages under the limits of issue 19, called directly: a memory
// budget checked before blocks are allocated, a floor on the voxel size, and
// interrupt checks inside integration, ray casting and marching cubes (not
// only between frames), so that SIGTERM stops a long frame promptly.
#include <csignal>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/tsdf/marching_cubes.h"
#include "libbundle/tsdf/raycast.h"
#include "libbundle/tsdf/tsdf_volume.h"
#include "libbundle/util/interrupt.h"

namespace bundle {
namespace {

CameraIntrinsics SmallCamera() {
  CameraIntrinsics camera;
  camera.name = "small";
  camera.width = 32;
  camera.height = 24;
  camera.fx = camera.fy = 25.6;
  camera.cx = 15.5;
  camera.cy = 11.5;
  return camera;
}

// A wall 1 m in front of the camera.
cv::Mat WallDepth() { return cv::Mat(24, 32, CV_32FC1, cv::Scalar(1.0f)); }

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Clears the interrupt flag however a test ends.
class InterruptFlag {
 public:
  explicit InterruptFlag(int signal_number) {
    SetInterruptSignalForTesting(signal_number);
  }
  ~InterruptFlag() { SetInterruptSignalForTesting(0); }
};

TEST(TsdfLimits, FrameThatPassesTheMemoryBudgetIsRefusedWhole) {
  TsdfOptions options;
  // Less than the wall's blocks at 1 cm; more than one block.
  options.max_memory_mb = 4.0 * TsdfBytesPerBlock() / (1024.0 * 1024.0);
  TsdfVolume volume(options);
  const Status status = volume.Integrate(WallDepth(), cv::Mat(), SmallCamera(),
                                         Pose3d::Identity());
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_TRUE(Contains(status.message(), "tsdf.max_memory_mb = "))
      << status.message();
  EXPECT_TRUE(Contains(status.message(), "tsdf.voxel_size = 0.01 m"))
      << status.message();
  EXPECT_EQ(volume.num_blocks(), 0);  // nothing of the frame was allocated

  options.max_memory_mb = 0.0;  // the default: half of the available memory
  TsdfVolume roomy(options);
  EXPECT_TRUE(
      roomy.Integrate(WallDepth(), cv::Mat(), SmallCamera(), Pose3d::Identity())
          .ok());
  EXPECT_GT(roomy.num_blocks(), 4);
  EXPECT_GT(DefaultTsdfMemoryBudgetMb(), 0.0);
}

TEST(TsdfLimits, VoxelsFinerThanTheDepthRangeResolvesAreInvalid) {
  TsdfOptions options;
  std::string error;
  options.voxel_size = 1e-7;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_TRUE(Contains(error, "tsdf.voxel_size = 1e-07")) << error;
  EXPECT_TRUE(Contains(error, "tsdf.max_depth")) << error;
  options.voxel_size = 0.0005;  // fine but meaningful: allowed
  EXPECT_TRUE(options.Validate(&error)) << error;
  options.max_memory_mb = -1.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_TRUE(Contains(error, "tsdf.max_memory_mb = -1")) << error;
}

TEST(TsdfLimits, SignalStopsIntegrationInsideTheFrame) {
  TsdfVolume volume{TsdfOptions()};
  InterruptFlag flag(SIGTERM);
  const Status status = volume.Integrate(WallDepth(), cv::Mat(), SmallCamera(),
                                         Pose3d::Identity());
  EXPECT_EQ(status.code(), StatusCode::kCancelled) << status.ToString();
  EXPECT_TRUE(Contains(status.message(), "SIGTERM during TSDF integration"))
      << status.message();
}

TEST(TsdfLimits, SignalStopsRayCastingAndMarchingCubes) {
  TsdfVolume volume{TsdfOptions()};
  ASSERT_TRUE(
      volume
          .Integrate(WallDepth(), cv::Mat(), SmallCamera(), Pose3d::Identity())
          .ok());
  // Without a signal both run (and find the wall).
  StatusOr<RaycastImages> images =
      Raycast(volume, SmallCamera(), Pose3d::Identity(), RaycastOptions());
  ASSERT_TRUE(images.ok()) << images.status().ToString();
  StatusOr<TriangleMesh> mesh = ExtractMesh(volume, MarchingCubesOptions());
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_GT(mesh->faces.size(), 0u);

  InterruptFlag flag(SIGINT);
  images = Raycast(volume, SmallCamera(), Pose3d::Identity(), RaycastOptions());
  EXPECT_EQ(images.status().code(), StatusCode::kCancelled);
  EXPECT_TRUE(Contains(images.status().message(), "during ray casting"))
      << images.status().message();
  mesh = ExtractMesh(volume, MarchingCubesOptions());
  EXPECT_EQ(mesh.status().code(), StatusCode::kCancelled);
  EXPECT_TRUE(Contains(mesh.status().message(), "during marching cubes"))
      << mesh.status().message();
}

}  // namespace
}  // namespace bundle
