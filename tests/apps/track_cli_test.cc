// `bundlekit track` configuration and failure handling on a tiny synthetic
// sequence (6 frames, 160x120): the tracking: keys through --config and
// --set, errors that name the key (exit 2) before any work, and a run that
// loses tracking.max_consecutive_lost frames in a row (exit 1, both files
// written, every frame in the trajectory).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "libbundle/io/trajectory_io.h"
#include "libbundle/synth/synth_writer.h"
#include "tests/testing/synthetic.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

class TrackCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScopedTempDir();
    const std::unique_ptr<SyntheticSequence> sequence =
        testing::MakeSyntheticSequence(
            testing::SyntheticTestOptions(6, 160, false));
    SynthWriteOptions write;
    write.show_progress = false;
    write.write_mesh = false;
    ASSERT_TRUE(
        WriteSyntheticSequence(*sequence, dir_->File("seq"), write).ok());
  }
  static void TearDownTestSuite() { delete dir_; }

  // Runs `bundlekit track` on the sequence with `arguments`; output in
  // dir_/name.
  static testing::CommandResult Track(const std::string& name,
                                      const std::string& arguments) {
    return testing::RunBundlekit("track " + dir_->File("seq") + " --camera " +
                                 dir_->File("seq/camera.yaml") + " --out " +
                                 dir_->File(name) + " --quiet " + arguments);
  }
  static nlohmann::json Report(const std::string& name) {
    std::ifstream in(dir_->File(name + "/report.json"));
    return nlohmann::json::parse(in);
  }

  static testing::ScopedTempDir* dir_;
};

testing::ScopedTempDir* TrackCli::dir_ = nullptr;

TEST_F(TrackCli, SetAndConfigChooseTheVariant) {
  testing::CommandResult r =
      Track("sym", "--method icp --set tracking.icp.metric=symmetric");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json report = Report("sym");
  EXPECT_EQ(report["mode"], "frame_to_frame");
  EXPECT_EQ(report["method"], "icp");
  EXPECT_EQ(report["metric"], "symmetric");
  EXPECT_EQ(report["lost_frames"], 0);

  testing::WriteTextFile(dir_->File("mine.yaml"),
                         "tracking:\n  icp:\n    sampling: stable\n"
                         "    num_samples: 500\n");
  r = Track("cfg", "--config " + dir_->File("mine.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  report = Report("cfg");
  EXPECT_EQ(report["mode"], "frame_to_model");  // the in-class default
  EXPECT_EQ(report["sampling"], "stable");
  EXPECT_EQ(report["lost_frames"], 0);
}

TEST_F(TrackCli, BadKeysExitTwoNamingTheKeyBeforeAnyWork) {
  struct Case {
    std::string arguments;
    std::string message;
  };
  for (const Case& c : {
           Case{"--set tracking.icp.metrik=symmetric",
                "unknown config key 'tracking.icp.metrik'"},
           Case{"--set tracking.icp.metric=plane",
                "tracking.icp.metric = 'plane'; must be one of "
                "point_to_point, point_to_plane, point_to_plane_lm, "
                "symmetric"},
           Case{"--set tracking.icp.max_distance=-1",
                "tracking.icp.max_distance = -1; must be > 0"},
           Case{"--set tracking.icp.random_seed=-3",
                "tracking.icp.random_seed = -3; must be in [0, 4294967295]"},
           Case{"--set tracking.raycast.min_weight=0",
                "tracking.raycast.min_weight = 0; must be > 0"},
           Case{"--set tracking.icp.iterations_per_level=[3]",
                "tracking.icp.iterations_per_level.size() = 1; must equal "
                "num_levels = 3"},
           Case{"--method fast", "--method = 'fast'; must be one of icp"},
       }) {
    const testing::CommandResult r = Track("bad", c.arguments);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos)
        << c.arguments << "\n"
        << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir_->File("bad/report.json")));
  }
}

TEST_F(TrackCli, StopsAfterMaxConsecutiveLostWithEveryFrameWritten) {
  // No alignment can have a million inliers: every frame after the first is
  // lost; the run stops at the second lost frame.
  const testing::CommandResult r =
      Track("lost",
            "--set tracking.icp.min_inliers=1000000 "
            "--set tracking.max_consecutive_lost=2");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("2 frames lost in a row "
                          "(tracking.max_consecutive_lost = 2)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("frames 3..5 written as invalid"), std::string::npos)
      << r.output;
  const StatusOr<Trajectory> trajectory =
      ReadTumTrajectory(dir_->File("lost/trajectory.txt"));
  ASSERT_TRUE(trajectory.ok()) << trajectory.status().ToString();
  ASSERT_EQ(trajectory->size(), 6u);
  EXPECT_TRUE((*trajectory)[0].valid);
  for (size_t i = 1; i < 6; ++i) EXPECT_FALSE((*trajectory)[i].valid) << i;
  const nlohmann::json report = Report("lost");
  EXPECT_EQ(report["tracked_frames"], 3);
  EXPECT_EQ(report["lost_frames"], 5);
  EXPECT_TRUE(report.contains("stopped"));
  EXPECT_NE(report["per_frame"][1]["message"].get<std::string>().find(
                "icp.min_inliers"),
            std::string::npos)
      << report["per_frame"][1];
}

}  // namespace
}  // namespace bundle
