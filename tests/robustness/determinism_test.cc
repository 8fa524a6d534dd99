// Determinism of `bundlekit reconstruct`: the same input gives the same
// trajectory.txt bytes run after run and for 1 and 2 threads (STYLE.md:
// parallelism only through ParallelFor with deterministic reductions).
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/robustness/robustness.h"

namespace bundle {
namespace testing {
namespace {

TEST(Determinism, TrajectoryBytesEqualForRunsAndThreadCounts) {
  ScopedTempDir dir;
  // A short stretch of the built-in synthetic loop (Kinect noise), small
  // images, no mesh: bundling decides the trajectory.
  WriteSmallCamera(dir.File("camera.yaml"), 160, 120);
  std::vector<std::string> trajectories;
  for (const int threads : {1, 2, 1, 2}) {
    const std::string out =
        dir.File("run" + std::to_string(trajectories.size()));
    const CommandResult run = RunBundlekit(
        "reconstruct --out " + Quote(out) + " --camera " +
        Quote(dir.File("camera.yaml")) + " --frames 14 --threads " +
        std::to_string(threads) + " --set write_mesh=false --quiet");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    trajectories.push_back(ReadFile(out + "/trajectory.txt"));
    ASSERT_FALSE(trajectories.back().empty());
  }
  EXPECT_EQ(trajectories[0], trajectories[2]) << "1 thread, two runs";
  EXPECT_EQ(trajectories[1], trajectories[3]) << "2 threads, two runs";
  EXPECT_EQ(trajectories[0], trajectories[1]) << "1 vs 2 threads";
}

}  // namespace
}  // namespace testing
}  // namespace bundle

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s PATH_TO_BUNDLEKIT\n", argv[0]);
    return 2;
  }
  return RUN_ALL_TESTS();
}
