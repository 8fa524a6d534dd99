// SIGINT / SIGTERM sent to a running `bundlekit reconstruct`: it stops at the
// next frame or stage, exits 1 saying where it stopped, leaves the earlier
// outputs (or those this run completed) intact and no temp file behind.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/io/trajectory_io.h"
#include "tests/robustness/robustness.h"

namespace bundle {
namespace testing {
namespace {

constexpr int kFrames = 12;

// A bundlekit process with its stdout and stderr in a file.
class Process {
 public:
  Process(const std::vector<std::string>& arguments,
          const std::string& log_path)
      : log_path_(log_path) {
    const std::string binary = BundlekitBinary();  // before fork
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd =
          ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(binary.c_str()));
      for (const std::string& a : arguments) {
        argv.push_back(const_cast<char*>(a.c_str()));
      }
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      std::_Exit(127);
    }
  }
  ~Process() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      Wait();
    }
  }
  bool Running() {
    if (exited_) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    return !exited_;
  }
  void Signal(int signal_number) { ::kill(pid_, signal_number); }
  int Wait() {
    if (!exited_) {
      int status = 0;
      ::waitpid(pid_, &status, 0);
      exited_ = true;
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    return exit_code_;
  }
  std::string Output() const { return ReadFile(log_path_); }

 private:
  std::string log_path_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
};

void Sleep(double seconds) {
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

// The built-in synthetic scene at 160x120 (camera written into `dir`).
std::vector<std::string> ReconstructArgs(const ScopedTempDir& dir,
                                         const std::string& out,
                                         int num_frames) {
  WriteSmallCamera(dir.File("camera.yaml"), 160, 120);
  return {"reconstruct",
          "--out",
          out,
          "--camera",
          dir.File("camera.yaml"),
          "--frames",
          std::to_string(num_frames),
          "--threads",
          "2"};
}

TEST(Interrupt, SigintDuringBundlingKeepsEarlierOutputs) {
  ScopedTempDir dir;
  EarlierOutputs outputs(dir.File("out"));
  // Long enough that the frames are still being read after 1 s (at 160x120
  // the chunk stages read ~40 frames/s here).
  Process run(ReconstructArgs(dir, outputs.dir(), 300), dir.File("log.txt"));
  Sleep(1.0);
  ASSERT_TRUE(run.Running()) << run.Output();
  run.Signal(SIGINT);
  const auto start = std::chrono::steady_clock::now();
  const int exit_code = run.Wait();
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  const std::string output = run.Output();
  EXPECT_EQ(exit_code, 1) << output;
  EXPECT_TRUE(Contains(output, "interrupted by SIGINT during bundling"))
      << output;
  // Stopped inside the reader or between chunks.
  EXPECT_TRUE(Contains(output, "stopped before frame") ||
              Contains(output, "stopped after reading"))
      << output;
  EXPECT_TRUE(Contains(output, "nothing was written")) << output;
  EXPECT_EQ(outputs.Changed(), std::vector<std::string>{});
  EXPECT_EQ(outputs.Leftovers(), std::vector<std::string>{});
  std::printf("stopped %.2f s after SIGINT\n", stop_s);
}

TEST(Interrupt, SigtermAfterTheTrajectoryKeepsIt) {
  ScopedTempDir dir;
  EarlierOutputs outputs(dir.File("out"));
  // Fine voxels make fusion the long stage.
  std::vector<std::string> args = ReconstructArgs(dir, outputs.dir(), kFrames);
  args.push_back("--set");
  args.push_back("tsdf.voxel_size=0.004");
  Process run(args, dir.File("log.txt"));
  // trajectory.txt is renamed into place when bundling is done; then the
  // run fuses the frames: signal it there.
  const std::string earlier = ReadFile(outputs.dir() + "/trajectory.txt");
  while (run.Running() &&
         ReadFile(outputs.dir() + "/trajectory.txt") == earlier) {
    Sleep(0.01);
  }
  ASSERT_TRUE(run.Running()) << "finished before the signal: " << run.Output();
  run.Signal(SIGTERM);
  const int exit_code = run.Wait();
  const std::string output = run.Output();
  EXPECT_EQ(exit_code, 1) << output;
  EXPECT_TRUE(Contains(output, "interrupted by SIGTERM during")) << output;
  EXPECT_TRUE(Contains(output, "trajectory.txt is complete")) << output;
  EXPECT_TRUE(Contains(output, "reports were not written")) << output;
  // The new trajectory is whole; report.json is still the earlier one.
  StatusOr<Trajectory> trajectory =
      ReadTumTrajectory(outputs.dir() + "/trajectory.txt");
  ASSERT_TRUE(trajectory.ok()) << trajectory.status().message();
  EXPECT_EQ(static_cast<int>(trajectory->size()), kFrames);
  const std::vector<std::string> changed = outputs.Changed();
  EXPECT_NE(std::find(changed.begin(), changed.end(), "trajectory.txt"),
            changed.end());
  EXPECT_EQ(std::find(changed.begin(), changed.end(), "report.json"),
            changed.end());
  EXPECT_EQ(outputs.Leftovers(), std::vector<std::string>{});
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
