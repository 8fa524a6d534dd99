// `bundlekit match`, run as a process on TUM fr1/xyz (../shared/data;
// skipped when absent): outputs per pair, pair specs, config errors.
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "libbundle/util/file_util.h"
#include "tests/testing/testing.h"

namespace {

using bundle::testing::RunBundlekit;

using RunResult = bundle::testing::CommandResult;

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

int CountLines(const std::string& path) {
  std::ifstream in(path);
  int lines = 0;
  std::string line;
  while (std::getline(in, line)) ++lines;
  return lines;
}

std::string Tum() { return bundle::testing::SharedDataPath("tum_fr1_xyz_300"); }

TEST(MatchCommand, WritesEveryOutputOfAPair) {
  if (Tum().empty()) GTEST_SKIP() << "tum_fr1_xyz_300 not found";
  bundle::testing::ScopedTempDir dir;
  const RunResult run = RunBundlekit(
      "match '" + Tum() + "' --pairs 10,0 --out '" + dir.path() + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "pair 0-10: accepted")) << run.output;
  const std::string pair_dir = dir.File("pair_0_10");
  const int csv_lines = CountLines(pair_dir + "/correspondences.csv");
  EXPECT_GT(csv_lines, 20);
  const bundle::StatusOr<std::string> json =
      bundle::ReadFileToString(pair_dir + "/pair.json");
  ASSERT_TRUE(json.ok());
  const nlohmann::json pair = nlohmann::json::parse(*json);
  EXPECT_TRUE(pair["accepted"].get<bool>());
  EXPECT_EQ(pair["stage"], "accepted");
  EXPECT_EQ(pair["counts"]["dense_verify"].get<int>(), csv_lines - 1);
  EXPECT_LE(pair["counts"]["raw"].get<int>(), 128);
  EXPECT_EQ(pair["cam_i_from_cam_j"]["t"].size(), 3u);
  ASSERT_TRUE(pair.contains("ground_truth"));
  // Both frames' depth was moved to the colour time (TUM depth is 8-17 ms
  // off), with the motion to their next frames.
  EXPECT_EQ(pair["depth_moved_to_color_time"],
            nlohmann::json::array({true, true}));
  EXPECT_GT(std::abs(pair["depth_offset_s"][0].get<double>()), 0.005);
  // Depth-free check of the Kabsch pose: its keypoints lie within a pixel
  // of their epipolar lines (measured 0.2 px), closer than under the motion
  // capture's pose (3.1 px on this pair).
  const double epipolar = pair["epipolar_median_px"].get<double>();
  EXPECT_LT(epipolar, 1.0);
  EXPECT_LT(epipolar, pair["ground_truth"]["epipolar_median_px"].get<double>());
  const bundle::StatusOr<std::string> png =
      bundle::ReadFileToString(pair_dir + "/matches.png");
  ASSERT_TRUE(png.ok());
  EXPECT_EQ(png->substr(1, 3), "PNG");
  EXPECT_EQ(CountLines(dir.File("summary.csv")), 2);
}

TEST(MatchCommand, ChunkAndAllToSpecs) {
  if (Tum().empty()) GTEST_SKIP() << "tum_fr1_xyz_300 not found";
  bundle::testing::ScopedTempDir dir;
  RunResult run =
      RunBundlekit("match '" + Tum() + "' --pairs chunk:0,3 --out '" +
                   dir.File("chunk") + "' --threads 2");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(CountLines(dir.File("chunk/summary.csv")), 1 + 6);
  EXPECT_TRUE(Contains(run.output, "6 of 6 pairs accepted")) << run.output;
  run = RunBundlekit("match '" + Tum() + "' --pairs all-to:2 --out '" +
                     dir.File("all") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(CountLines(dir.File("all/summary.csv")), 1 + 2);
  EXPECT_EQ(CountLines(dir.File("all/pair_1_2/correspondences.csv")) > 1, true);
}

TEST(MatchCommand, ConfigAndOverridesChangeTheFilters) {
  if (Tum().empty()) GTEST_SKIP() << "tum_fr1_xyz_300 not found";
  bundle::testing::ScopedTempDir dir;
  // A surface area no pair reaches: rejected at that stage.
  bundle::testing::WriteTextFile(dir.File("strict.yaml"),
                                 "filters:\n  min_surface_area: 100.0\n"
                                 "tsdf:\n  voxel_size: 0.01\n");
  const RunResult run = RunBundlekit(
      "match '" + Tum() + "' --pairs 0,5 --out '" + dir.File("out") +
      "' --config '" + dir.File("strict.yaml") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "rejected at surface_area")) << run.output;
  EXPECT_TRUE(Contains(run.output, "0 of 1 pairs accepted")) << run.output;
}

TEST(MatchCommand, BadUsageIsExitCode2) {
  bundle::testing::ScopedTempDir dir;
  const std::string sequence = Tum().empty() ? dir.path() : Tum();
  RunResult run =
      RunBundlekit("match '" + sequence + "' --out '" + dir.File("o") + "'");
  EXPECT_EQ(run.exit_code, 2) << run.output;  // --pairs missing
  if (Tum().empty()) return;
  run = RunBundlekit("match '" + sequence + "' --pairs 0,100000 --out '" +
                     dir.File("o") + "'");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(run.output, "past the last frame")) << run.output;
  run = RunBundlekit("match '" + sequence + "' --pairs three:1 --out '" +
                     dir.File("o") + "'");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(run.output, "I,J | chunk:START,END | all-to:K"))
      << run.output;
  run = RunBundlekit("match '" + sequence + "' --pairs 0,1 --out '" +
                     dir.File("o") + "' --set filters.min_surface_areaa=1");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(run.output, "filters.min_surface_areaa")) << run.output;
  run = RunBundlekit("match '" + sequence + "' --pairs 0,1 --out '" +
                     dir.File("o") + "' --set filters.kabsch_max_residual=-1");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(run.output, "filters.kabsch_max_residual = -1"))
      << run.output;
  run = RunBundlekit("match '" + sequence + "' --pairs 0,1 --out '" +
                     dir.File("o") + "' --set features.type=surf");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Contains(run.output, "must be one of sift, orb")) << run.output;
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
