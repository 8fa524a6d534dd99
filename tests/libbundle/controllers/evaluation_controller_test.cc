// EvaluationController on two small TUM trajectories: report.json's keys,
// the text table, the warning for too few matched poses, and the option
// checks naming the flag.
#include "libbundle/controllers/evaluation_controller.h"

#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/io/trajectory_io.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

class RecordingObserver : public EvaluationObserver {
 public:
  void OnWarning(const std::string& warning) override {
    warnings.push_back(warning);
  }
  std::vector<std::string> warnings;
};

// Ground truth and a noisy estimate of `num_poses` poses, 30 Hz.
void WriteTrajectories(const testing::ScopedTempDir& dir, int num_poses) {
  std::mt19937 rng(3);
  Trajectory gt;
  Trajectory est;
  for (int i = 0; i < num_poses; ++i) {
    const Pose3d pose = testing::RandomPose(&rng, 0.5, 1.0);
    gt.push_back({i / 30.0, pose, true});
    est.push_back(
        {i / 30.0, pose * testing::RandomPose(&rng, 0.01, 0.01), true});
  }
  ASSERT_TRUE(WriteTumTrajectory(dir.File("gt.txt"), gt).ok());
  ASSERT_TRUE(WriteTumTrajectory(dir.File("est.txt"), est).ok());
}

EvaluationOptions TrajectoryOptions(const testing::ScopedTempDir& dir) {
  EvaluationOptions options;
  options.gt = dir.File("gt.txt");
  options.est = dir.File("est.txt");
  RpeOptions frames;
  frames.unit = RpeUnit::kFrames;
  options.rpe = {RpeOptions(), frames};
  options.plot = dir.File("plot.svg");
  return options;
}

TEST(EvaluationController, JsonTextAndPlotOfTrajectories) {
  testing::ScopedTempDir dir;
  WriteTrajectories(dir, 40);
  RecordingObserver observer;
  StatusOr<EvaluationResult> result =
      EvaluationController(TrajectoryOptions(dir)).Run(&observer);
  ASSERT_TRUE(result.ok()) << result.status().message();
  std::vector<std::string> keys;
  for (const auto& [key, value] : result->json.items()) keys.push_back(key);
  EXPECT_EQ(keys, std::vector<std::string>(
                      {"ate", "estimate", "ground_truth", "plot", "rpe"}));
  EXPECT_EQ(result->json["ate"]["matched"], 40);
  for (const char* key :
       {"count", "rmse", "mean", "median", "std", "min", "max", "matched",
        "max_difference", "scale", "scale_estimated"}) {
    EXPECT_TRUE(result->json["ate"].contains(key)) << key;
  }
  ASSERT_EQ(result->json["rpe"].size(), 2u);
  EXPECT_EQ(result->json["rpe"][1]["unit"], "f");
  EXPECT_TRUE(result->json["rpe"][1].contains("translation"));
  EXPECT_EQ(result->text.rfind("ground truth:  " + dir.File("gt.txt"), 0), 0u)
      << result->text;
  EXPECT_NE(result->text.find("plot:          "), std::string::npos);
  EXPECT_NE(result->plot_svg.find("<svg"), std::string::npos);
  EXPECT_GE(result->report.num_figures(), 1);
  EXPECT_TRUE(observer.warnings.empty());
}

TEST(EvaluationController, WarnsAboutTooFewMatchedPoses) {
  testing::ScopedTempDir dir;
  WriteTrajectories(dir, 3);
  RecordingObserver observer;
  StatusOr<EvaluationResult> result =
      EvaluationController(TrajectoryOptions(dir)).Run(&observer);
  ASSERT_TRUE(result.ok()) << result.status().message();
  ASSERT_EQ(observer.warnings.size(), 1u);
  EXPECT_EQ(observer.warnings[0].rfind("only 3 matched pose(s)", 0), 0u);
}

TEST(EvaluationController, OptionsNameTheFlag) {
  std::string error;
  EvaluationOptions options;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("nothing to evaluate"), std::string::npos);
  options.gt = "gt.txt";
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "--gt and --est go together");
  options.gt.clear();
  options.mesh = "a.ply";
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "--mesh and --gt-mesh go together");
  options.gt_mesh = "b.ply";
  options.plot = "plot.svg";
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "--plot needs --gt and --est");
  options.plot.clear();
  EXPECT_TRUE(options.Validate(&error)) << error;
  StatusOr<EvaluationResult> result =
      EvaluationController(EvaluationOptions()).Run(nullptr);
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace bundle
