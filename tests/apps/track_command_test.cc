// `bundlekit track` end to end: exit codes, outputs, and the frame-to-model
// ATE on the first 100 frames of TUM fr1/xyz (skipped when absent).
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "libbundle/io/trajectory_io.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::RunBundlekit;

// Just above what was measured (see the commit message).
constexpr double kFr1XyzAteBound = 0.021;  // metres; measured 0.0187

TEST(TrackCommand, BadUsageIsExitCode2) {
  testing::ScopedTempDir dir;
  EXPECT_EQ(RunBundlekit("track " + dir.path() + " --out " + dir.File("out") +
                         " --method foo --quiet")
                .exit_code,
            2);
}

TEST(TrackCommand, MissingSequenceFails) {
  testing::ScopedTempDir dir;
  EXPECT_NE(RunBundlekit("track " + dir.File("none") + " --out " +
                         dir.File("out") + " --quiet")
                .exit_code,
            0);
}

TEST(TrackCommand, FrameToModelOnTumFr1Xyz) {
  const std::string data = testing::SharedDataPath("tum_fr1_xyz_300");
  if (data.empty()) GTEST_SKIP() << "tum_fr1_xyz_300 not in shared data";
  testing::ScopedTempDir dir;
  const std::string out = dir.File("out");
  ASSERT_EQ(RunBundlekit("track " + data + " --out " + out +
                         " --method icp-model --max-frames 100 "
                         "--downsample 1 --voxel-size 0.02 --quiet")
                .exit_code,
            0);
  const StatusOr<Trajectory> trajectory =
      ReadTumTrajectory(out + "/trajectory.txt");
  ASSERT_TRUE(trajectory.ok()) << trajectory.status().ToString();
  EXPECT_EQ(trajectory->size(), 100u);
  std::ifstream in(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["frames"], 100);
  EXPECT_EQ(report["per_frame"].size(), 100u);
  ASSERT_TRUE(report.contains("ate")) << report.dump(2);
  const double ate = report["ate"]["rmse"];
  std::cout << "fr1/xyz 100 frames, frame-to-model at 320x240: ATE "
            << ate * 100 << " cm, lost " << report["lost_frames"] << ", "
            << report["ms_per_frame"] << " ms/frame\n";
  EXPECT_LT(ate, kFr1XyzAteBound);
  EXPECT_LE(report["lost_frames"].get<int>(), 2);
}

}  // namespace
}  // namespace bundle
