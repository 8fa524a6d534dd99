// `bundlekit info`, run as a process: output and exit codes.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "tests/libbundle/io/sequence_fixtures.h"
#include "tests/testing/testing.h"

namespace {

using bundle::testing::RunBundlekit;

using RunResult = bundle::testing::CommandResult;

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A 3-frame TUM folder of 8x6 images with GT for frames 0 and 1.
std::string WriteTum(const bundle::testing::ScopedTempDir& dir) {
  std::string rgb = "# file: 'rgbd_dataset_freiburg3_office.bag'\n", depth;
  for (int k = 0; k < 3; ++k) {
    const std::string t = std::to_string(5.0 + 0.5 * k);
    rgb += t + " rgb/" + t + ".png\n";
    depth += t + " depth/" + t + ".png\n";
    bundle::testing::WritePng(dir.File("tum/rgb/" + t + ".png"),
                              bundle::testing::FixtureColor(k));
    bundle::testing::WritePng(dir.File("tum/depth/" + t + ".png"),
                              bundle::testing::FixtureRawDepth(5000));
  }
  bundle::testing::WriteTextFile(dir.File("tum/rgb.txt"), rgb);
  bundle::testing::WriteTextFile(dir.File("tum/depth.txt"), depth);
  bundle::testing::WriteTextFile(dir.File("tum/groundtruth.txt"),
                                 "5.0 0 0 0 0 0 0 1\n5.5 1 0 0 0 0 0 1\n");
  return dir.File("tum");
}

TEST(InfoCommand, DescribesATumFolder) {
  bundle::testing::ScopedTempDir dir;
  const std::string path = WriteTum(dir);
  const std::string camera = bundle::testing::WriteFixtureCamera(dir.path());
  RunResult run = RunBundlekit("info '" + path + "' --camera '" + camera + "'");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "format:        tum")) << run.output;
  EXPECT_TRUE(Contains(run.output, "frames:        3")) << run.output;
  EXPECT_TRUE(Contains(run.output, "resolution:    8x6")) << run.output;
  EXPECT_TRUE(Contains(run.output, "given explicitly")) << run.output;
  EXPECT_TRUE(Contains(run.output, "depth scale:   5000")) << run.output;
  EXPECT_TRUE(Contains(run.output, "5.000000 .. 6.000000 (1.000 s"))
      << run.output;
  EXPECT_TRUE(
      Contains(run.output, "2/3 frames: 2 exact, 0 interpolated, 1 none"))
      << run.output;
  EXPECT_TRUE(Contains(run.output,
                       "5.500000 .. end: frames 2, 0 "
                       "interpolated, 1 without GT"))
      << run.output;
}

TEST(InfoCommand, CameraFromTheHeaderAndSizeMismatch) {
  bundle::testing::ScopedTempDir dir;
  const std::string path = WriteTum(dir);
  // Without --camera the header picks tum_fr3 (640x480): frame 0 does not
  // fit it, which info reports with exit code 1.
  RunResult run = RunBundlekit("info '" + path + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(Contains(run.output, "camera:        tum_fr3")) << run.output;
  EXPECT_TRUE(Contains(run.output, "freiburg3")) << run.output;
  EXPECT_TRUE(Contains(run.output, "8x6 but camera 'tum_fr3' is 640x480"))
      << run.output;
}

TEST(InfoCommand, BadUsageAndMissingDataExitCodes) {
  bundle::testing::ScopedTempDir dir;
  const std::string path = WriteTum(dir);
  RunResult run = RunBundlekit("info '" + path + "' --format kitti");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  run = RunBundlekit("info '" + path + "' --camera tum_fr9");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(run.output, "valid presets")) << run.output;
  run = RunBundlekit("info '" + dir.File("nope") + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(Contains(run.output, "does not exist")) << run.output;
  run = RunBundlekit("info");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  run = RunBundlekit("info --help");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "--camera")) << run.output;
}

TEST(InfoCommand, SharedFr1Xyz300) {
  const std::string path = bundle::testing::SharedDataPath("tum_fr1_xyz_300");
  if (path.empty()) GTEST_SKIP() << "shared data tum_fr1_xyz_300 absent";
  RunResult run = RunBundlekit("info '" + path + "'");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "frames:        300")) << run.output;
  EXPECT_TRUE(Contains(run.output,
                       "camera:        tum_fr1 (640x480, fx "
                       "517.306408, fy 516.469215"))
      << run.output;
  EXPECT_TRUE(Contains(run.output, "300/300 frames")) << run.output;
  EXPECT_TRUE(Contains(run.output, "1305031108.8357")) << run.output;
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s PATH_TO_BUNDLEKIT\n", argv[0]);
    return 2;
  }
  return RUN_ALL_TESTS();
}
