// Faults beyond the input (issue 19): a full disk under every command that
// writes, and SIGKILL at random points of a reconstruct. A full disk must end
// the run with exit 1 naming the file, leaving no partial final file, no
// temp file and the earlier outputs intact; a killed run must leave every
// final file complete (atomic rename) and the next run must succeed.
//
// The full disk is a 2 MiB tmpfs the test mounts, which needs root (or
// CAP_SYS_ADMIN); elsewhere those tests are skipped and say so.
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "libbundle/io/ply.h"
#include "libbundle/io/trajectory_io.h"
#include "tests/robustness/robustness.h"

namespace bundle {
namespace testing {
namespace {

constexpr int kWidth = 32;
constexpr int kHeight = 24;
constexpr int kFrames = 4;

// A 2 MiB tmpfs at `path`, unmounted by the destructor.
class SmallTmpfs {
 public:
  explicit SmallTmpfs(const std::string& path) : path_(path) {
    std::filesystem::create_directories(path);
    mounted_ = ::mount("tmpfs", path.c_str(), "tmpfs", 0, "size=2m") == 0;
  }
  ~SmallTmpfs() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  // Writes a filler file until the filesystem refuses more.
  void Fill() const {
    std::FILE* f = std::fopen((path_ + "/filler").c_str(), "wb");
    ASSERT_NE(f, nullptr);
    const std::vector<char> block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size() &&
           std::fflush(f) == 0) {
    }
    std::fclose(f);
  }

 private:
  std::string path_;
  bool mounted_ = false;
};

class DiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    sequence_ = dir_.File("seq");
    CopyFolder(SmallSequence(kFrames, kWidth, kHeight), sequence_);
    disk_ = std::make_unique<SmallTmpfs>(dir_.File("disk"));
    if (!disk_->mounted()) {
      GTEST_SKIP() << "cannot mount a tmpfs (needs root): disk-full cases "
                      "not run";
    }
    outputs_ = std::make_unique<EarlierOutputs>(dir_.File("disk/out"));
    disk_->Fill();
  }
  std::string SequenceArgs() const {
    return Quote(sequence_) + " --camera " + Quote(sequence_ + "/camera.yaml");
  }
  void ExpectFailedCleanly(const CommandResult& run) const {
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_TRUE(Contains(run.output, outputs_->dir())) << run.output;
    EXPECT_TRUE(Contains(run.output, "No space left on device")) << run.output;
    EXPECT_FALSE(Contains(run.output, ".tmp.")) << run.output;
    EXPECT_EQ(outputs_->Changed(), std::vector<std::string>{});
    EXPECT_EQ(outputs_->Leftovers(), std::vector<std::string>{});
  }

  ScopedTempDir dir_;
  std::string sequence_;
  std::unique_ptr<SmallTmpfs> disk_;
  std::unique_ptr<EarlierOutputs> outputs_;
};

TEST_F(DiskFull, Reconstruct) {
  ExpectFailedCleanly(RunBundlekit(
      "reconstruct " + SequenceArgs() + " --out " + Quote(outputs_->dir()) +
      " --set frames.dense.width=16 --set frames.dense.height=12 --quiet"));
}

TEST_F(DiskFull, Track) {
  ExpectFailedCleanly(RunBundlekit("track " + SequenceArgs() + " --out " +
                                   Quote(outputs_->dir()) + " --quiet"));
}

TEST_F(DiskFull, Match) {
  ExpectFailedCleanly(RunBundlekit(
      "match " + SequenceArgs() + " --pairs 0,1 --out " +
      Quote(outputs_->dir()) +
      " --set frames.dense.width=16 --set frames.dense.height=12"));
}

TEST_F(DiskFull, EvalAndSynth) {
  const std::string gt = Quote(sequence_ + "/groundtruth.txt");
  ExpectFailedCleanly(RunBundlekit("eval --gt " + gt + " --est " + gt +
                                   " --out " + Quote(outputs_->dir())));
  ExpectFailedCleanly(RunBundlekit(
      "synth --out " + Quote(outputs_->dir()) + " --frames 2 --camera " +
      Quote(sequence_ + "/camera.yaml") + " --quiet"));
}

// --- SIGKILL mid-write -------------------------------------------------------

// Runs bundlekit with `arguments`, SIGKILLs it after `seconds` unless it
// ended before; true if it was killed.
bool RunAndKill(const std::vector<std::string>& arguments, double seconds) {
  const std::string binary = BundlekitBinary();  // before fork
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(binary.c_str()));
    for (const std::string& a : arguments) {
      argv.push_back(const_cast<char*>(a.c_str()));
    }
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return true;
}

// Every final output present parses completely.
void ExpectOutputsComplete(const std::string& out, int trial) {
  const std::string trajectory = out + "/trajectory.txt";
  if (std::filesystem::exists(trajectory)) {
    StatusOr<Trajectory> t = ReadTumTrajectory(trajectory);
    ASSERT_TRUE(t.ok()) << "trial " << trial << ": " << t.status().message();
    EXPECT_EQ(static_cast<int>(t->size()), kFrames) << "trial " << trial;
  }
  const std::string mesh = out + "/mesh.ply";
  if (std::filesystem::exists(mesh)) {
    StatusOr<TriangleMesh> m = ReadPly(mesh);
    EXPECT_TRUE(m.ok()) << "trial " << trial << ": " << m.status().message();
  }
  const std::string report = out + "/report.json";
  if (std::filesystem::exists(report)) {
    EXPECT_FALSE(
        nlohmann::json::parse(ReadFile(report), nullptr, false).is_discarded())
        << "trial " << trial << ": report.json does not parse";
  }
  const std::string html = out + "/report.html";
  if (std::filesystem::exists(html)) {
    EXPECT_TRUE(Contains(ReadFile(html), "</html>"))
        << "trial " << trial << ": report.html is cut";
  }
}

TEST(KilledMidWrite, FinalFilesAreCompleteAndTheNextRunSucceeds) {
  ScopedTempDir dir;
  const std::string sequence = dir.File("seq");
  CopyFolder(SmallSequence(kFrames, kWidth, kHeight), sequence);
  const std::string out = dir.File("out");
  const std::vector<std::string> arguments = {"reconstruct",
                                              sequence,
                                              "--camera",
                                              sequence + "/camera.yaml",
                                              "--out",
                                              out,
                                              "--set",
                                              "frames.dense.width=16",
                                              "--set",
                                              "frames.dense.height=12",
                                              "--quiet",
                                              "--threads",
                                              "1"};
  // How long a whole run takes here, to spread the kills over it.
  const auto start = std::chrono::steady_clock::now();
  ASSERT_FALSE(RunAndKill(arguments, 120.0)) << "a whole run took > 120 s";
  const double run_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  ExpectOutputsComplete(out, -1);
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> when(0.0, run_s);
  int killed = 0;
  for (int trial = 0; trial < 20; ++trial) {
    killed += RunAndKill(arguments, when(rng)) ? 1 : 0;
    ExpectOutputsComplete(out, trial);
  }
  std::printf("%d of 20 runs killed (a whole run: %.2f s)\n", killed, run_s);
  EXPECT_GT(killed, 0);
  const CommandResult next = RunCommand(
      Quote(BundlekitBinary()) + " reconstruct " + Quote(sequence) +
      " --camera " + Quote(sequence + "/camera.yaml") + " --out " + Quote(out) +
      " --set frames.dense.width=16 --set frames.dense.height=12 --quiet" +
      " 2>&1");
  EXPECT_EQ(next.exit_code, 0) << next.output;
  ExpectOutputsComplete(out, 20);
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
