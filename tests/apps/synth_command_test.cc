// `bundlekit synth`, run as a process: the folder it writes reads back with
// `bundlekit info` (GT for every frame), same seed same bytes, exit codes.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "libbundle/util/file_util.h"
#include "tests/testing/testing.h"

namespace {

using bundle::testing::RunBundlekit;

using RunResult = bundle::testing::CommandResult;

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string Read(const std::string& path) {
  bundle::StatusOr<std::string> text = bundle::ReadFileToString(path);
  return text.ok() ? *text : std::string("<missing " + path + ">");
}

TEST(SynthCommand, WritesASequenceThatInfoReadsWithGroundTruth) {
  bundle::testing::ScopedTempDir dir;
  const std::string out = dir.File("room");
  RunResult run = RunBundlekit("synth --out '" + out + "' --frames 5 --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = RunBundlekit("info '" + out + "'");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "format:        tum")) << run.output;
  EXPECT_TRUE(Contains(run.output, "frames:        5")) << run.output;
  EXPECT_TRUE(Contains(run.output, "resolution:    640x480")) << run.output;
  EXPECT_TRUE(Contains(run.output, "camera:        primesense_default"))
      << run.output;
  EXPECT_TRUE(Contains(run.output, "5/5 frames: 5 exact, 0 interpolated"))
      << run.output;
  for (const char* name : {"gt_mesh.ply", "scene.json", "camera.yaml"}) {
    EXPECT_NE(Read(bundle::JoinPath(out, name)).size(), 0u) << name;
  }
  EXPECT_TRUE(Contains(Read(bundle::JoinPath(out, "scene.json")),
                       "\"scene\": \"room\""));
}

TEST(SynthCommand, DistortedCameraIsNamedInTheHeader) {
  bundle::testing::ScopedTempDir dir;
  const std::string out = dir.File("fr1");
  RunResult run = RunBundlekit("synth --out '" + out +
                               "' --frames 2 --camera tum_fr1 --scene desk "
                               "--trajectory sweep --no-mesh --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = RunBundlekit("info '" + out + "'");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "camera:        tum_fr1")) << run.output;
  EXPECT_TRUE(Contains(run.output, "2/2 frames: 2 exact")) << run.output;
}

TEST(SynthCommand, SameSeedSameBytes) {
  bundle::testing::ScopedTempDir dir;
  const std::string args =
      " --frames 2 --scene corridor --trajectory fast --seed 7 --no-mesh "
      "--quiet";
  ASSERT_EQ(
      RunBundlekit("synth --out '" + dir.File("a") + "'" + args).exit_code, 0);
  ASSERT_EQ(
      RunBundlekit("synth --threads 1 --out '" + dir.File("b") + "'" + args)
          .exit_code,
      0);
  for (const char* name :
       {"rgb.txt", "depth.txt", "groundtruth.txt", "scene.json"}) {
    EXPECT_EQ(Read(dir.File(std::string("a/") + name)),
              Read(dir.File(std::string("b/") + name)))
        << name;
  }
  // The images, listed in rgb.txt / depth.txt.
  const std::string rgb = Read(dir.File("a/rgb.txt"));
  const size_t png = rgb.find("rgb/");
  ASSERT_NE(png, std::string::npos);
  const std::string first = rgb.substr(png, rgb.find('\n', png) - png);
  EXPECT_EQ(Read(dir.File("a/" + first)), Read(dir.File("b/" + first)));
}

TEST(SynthCommand, BadUsageExitsWithTwo) {
  bundle::testing::ScopedTempDir dir;
  const std::string out = " --out '" + dir.File("x") + "'";
  RunResult run = RunBundlekit("synth" + out + " --scene kitchen");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(
      run.output, "scene = 'kitchen'; must be one of room, desk, corridor"))
      << run.output;
  run = RunBundlekit("synth" + out + " --trajectory circle");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  run = RunBundlekit("synth" + out + " --noise heavy");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(run.output, "must be one of none, kinect"))
      << run.output;
  run = RunBundlekit("synth" + out + " --frames 0");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(run.output, "synth.num_frames = 0; must be >= 1"))
      << run.output;
  run = RunBundlekit("synth" + out + " --camera tum_fr9");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  run = RunBundlekit("synth --frames 2");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  run = RunBundlekit("synth --help");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "--trajectory")) << run.output;
}

// An --out that names a file is a bad option value (exit 2), as `--out ""`.
TEST(SynthCommand, OutputThatIsAFileExitsWithTwo) {
  bundle::testing::ScopedTempDir dir;
  bundle::testing::WriteTextFile(dir.File("file"), "x");
  const RunResult run =
      RunBundlekit("synth --out '" + dir.File("file") + "' --frames 1 --quiet");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(run.output, "exists and is not a folder")) << run.output;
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
