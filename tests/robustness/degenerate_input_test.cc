// Degenerate but well-formed data fed to `bundlekit reconstruct`: it must
// finish, report what it could not do (per frame, per solve) and write
// complete outputs, never crash or write a non-finite pose.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "libbundle/io/trajectory_io.h"
#include "tests/robustness/robustness.h"

namespace bundle {
namespace testing {
namespace {

constexpr int kWidth = 80;
constexpr int kHeight = 60;

class DegenerateInput : public ::testing::Test {
 protected:
  void UseSequence(int num_frames) {
    sequence_ = dir_.File("seq");
    CopyFolder(SmallSequence(num_frames, kWidth, kHeight), sequence_);
    outputs_ = std::make_unique<EarlierOutputs>(dir_.File("out"));
  }
  std::string Seq(const std::string& name) const {
    return sequence_ + "/" + name;
  }
  // Every "timestamp file" entry of a list.
  std::vector<std::string> ListFiles(const std::string& list) const {
    std::ifstream in(Seq(list));
    std::vector<std::string> files;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      files.push_back(line.substr(line.find(' ') + 1));
    }
    return files;
  }
  CommandResult Reconstruct(const std::string& extra = "") const {
    return RunBundlekit("reconstruct " + Quote(sequence_) + " --out " +
                        Quote(outputs_->dir()) + " --camera " +
                        Quote(Seq("camera.yaml")) + " --threads 2 " + extra);
  }
  // The run finished (exit 0), replaced every output, left no temp file,
  // and wrote a finite trajectory with one line per frame.
  Trajectory ExpectCompleteRun(const CommandResult& run, int num_frames) {
    EXPECT_EQ(run.exit_code, 0) << run.output;
    EXPECT_EQ(outputs_->Changed().size(), 3u) << run.output;
    EXPECT_EQ(outputs_->Leftovers(), std::vector<std::string>{});
    StatusOr<Trajectory> trajectory =
        ReadTumTrajectory(outputs_->dir() + "/trajectory.txt");
    EXPECT_TRUE(trajectory.ok()) << trajectory.status().message();
    if (!trajectory.ok()) return {};
    EXPECT_EQ(static_cast<int>(trajectory->size()), num_frames);
    for (const StampedPose& p : *trajectory) {
      EXPECT_TRUE(p.world_from_cam.translation().allFinite());
    }
    return *trajectory;
  }
  nlohmann::json Report() const {
    return nlohmann::json::parse(ReadFile(outputs_->dir() + "/report.json"));
  }

  ScopedTempDir dir_;
  std::string sequence_;
  std::unique_ptr<EarlierOutputs> outputs_;
};

int NumValid(const Trajectory& trajectory) {
  int n = 0;
  for (const StampedPose& p : trajectory) n += p.valid ? 1 : 0;
  return n;
}

TEST_F(DegenerateInput, OneFrameSequence) {
  UseSequence(1);
  const Trajectory trajectory = ExpectCompleteRun(Reconstruct(), 1);
  ASSERT_EQ(trajectory.size(), 1u);
  EXPECT_TRUE(trajectory[0].valid);
  EXPECT_EQ(Report()["frames"], 1);
}

TEST_F(DegenerateInput, AllBlackFrames) {
  UseSequence(4);
  for (const std::string& file : ListFiles("rgb.txt")) {
    ASSERT_TRUE(
        cv::imwrite(Seq(file), cv::Mat::zeros(kHeight, kWidth, CV_8UC3)));
  }
  const CommandResult run = Reconstruct();
  const Trajectory trajectory = ExpectCompleteRun(run, 4);
  // Black frames have no keypoints: a frame is either placed by the depth
  // alone (ICP fallback), and then correctly, or reported with a reason.
  const nlohmann::json report = Report();
  EXPECT_EQ(report["invalid_frames"].get<int>(), 4 - NumValid(trajectory));
  for (const auto& invalid : report["invalid"]) {
    EXPECT_FALSE(invalid["reason"].get<std::string>().empty());
  }
  if (NumValid(trajectory) > 1) {
    EXPECT_LT(report["evaluation"]["ate"]["rmse"].get<double>(), 0.02)
        << run.output;
  }
}

// Without depth no frame can be placed: that is a failed run (exit 1) that
// says why per frame and leaves the earlier outputs alone.
TEST_F(DegenerateInput, AllZeroDepthFrames) {
  UseSequence(4);
  for (const std::string& file : ListFiles("depth.txt")) {
    ASSERT_TRUE(
        cv::imwrite(Seq(file), cv::Mat::zeros(kHeight, kWidth, CV_16UC1)));
  }
  const CommandResult run = Reconstruct();
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(Contains(run.output, "no frame got a pose (4 frames)"))
      << run.output;
  EXPECT_TRUE(Contains(run.output, "frame 0: no usable depth")) << run.output;
  EXPECT_TRUE(Contains(run.output, "nothing was written")) << run.output;
  EXPECT_EQ(outputs_->Changed(), std::vector<std::string>{});
  EXPECT_EQ(outputs_->Leftovers(), std::vector<std::string>{});
}

TEST_F(DegenerateInput, TexturelessWall) {
  UseSequence(4);
  // A flat grey wall 1.5 m in front of every frame: no keypoints and
  // no geometry to register against.
  for (const std::string& file : ListFiles("rgb.txt")) {
    ASSERT_TRUE(cv::imwrite(
        Seq(file), cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar::all(128))));
  }
  for (const std::string& file : ListFiles("depth.txt")) {
    ASSERT_TRUE(cv::imwrite(
        Seq(file), cv::Mat(kHeight, kWidth, CV_16UC1, cv::Scalar(7500))));
  }
  const CommandResult run = Reconstruct();
  const Trajectory trajectory = ExpectCompleteRun(run, 4);
  const nlohmann::json report = Report();
  EXPECT_EQ(report["invalid_frames"].get<int>(), 4 - NumValid(trajectory));
  // Whatever is kept is not a wild guess: at most the first frame (the
  // gauge) or frames the wall cannot have moved.
  for (const StampedPose& p : trajectory) {
    if (p.valid) EXPECT_LT(p.world_from_cam.translation().norm(), 0.5);
  }
}

TEST_F(DegenerateInput, DivergingSolveIsGuarded) {
  UseSequence(4);
  // Weights this large overflow the cost and gradient: the NaN guard must
  // keep every solver from moving to non-finite poses, the summaries must
  // say so and the run must finish with the poses it had.
  std::string weights;
  for (const char* level : {"local", "global", "refine"}) {
    for (const char* term : {"sparse_weight", "depth_weight"}) {
      weights += std::string(" --set ") + level + "." + term + "=1e308";
    }
  }
  const CommandResult run = Reconstruct(weights);
  ExpectCompleteRun(run, 4);
  const nlohmann::json report = Report();
  const std::string text = report.dump();
  EXPECT_TRUE(Contains(text, "initial cost or gradient is not finite")) << text;
  EXPECT_TRUE(
      Contains(report["refine"]["message"].get<std::string>(), "failed"))
      << text;
  EXPECT_LT(report["evaluation"]["ate"]["rmse"].get<double>(), 0.05) << text;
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
