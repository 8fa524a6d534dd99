// Regression of `bundlekit compare` (label regression): every solver config
// in configs/solvers reaches the CHOLMOD reference cost of the same energy
// (the reference compare runs per robust loss) within the tolerance the
// config states (compare.cost_tolerance), on a small sparse + dense problem
// with outliers; and compare on a synthetic sequence evaluates the keyframes
// against ground truth. Prints measured vs bound for each.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "libbundle/io/bundle_problem_io.h"
#include "libbundle/util/file_util.h"
#include "tests/regression/bounds.h"
#include "tests/testing/synthetic_bundle.h"
#include "tests/testing/testing.h"

#ifndef BUNDLE_SOURCE_DIR
#error "BUNDLE_SOURCE_DIR must point at the repository"
#endif

namespace bundle {
namespace {

using testing::Bound;

std::string SolverConfigFiles() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::string(BUNDLE_SOURCE_DIR) + "/configs/solvers")) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::string all;
  for (const std::string& f : files) all += " " + f;
  return all;
}

nlohmann::json ReadJson(const std::string& path) {
  StatusOr<std::string> text = ReadFileToString(path);
  EXPECT_TRUE(text.ok()) << path;
  return text.ok() ? nlohmann::json::parse(*text) : nlohmann::json();
}

TEST(CompareRegression, EverySolverConfigReachesTheReferenceCost) {
  ASSERT_FALSE(testing::BundlekitBinary().empty())
      << "pass the bundlekit binary as argument";
  testing::ScopedTempDir dir;
  testing::SyntheticBundleOptions options;
  options.num_poses = 16;
  options.points_per_pair = 30;
  options.noise = 0.002;
  options.outlier_fraction = 0.05;
  options.outlier_offset = 0.1;
  options.dense = true;
  // A start as after the local solves (Tukey's biweight needs one: residuals
  // beyond its scale get no weight).
  options.init_rotation_noise = 0.01;
  options.init_translation_noise = 0.01;
  options.seed = 7;
  testing::SyntheticBundle bundle = testing::MakeSyntheticBundle(options);
  bundle.problem.terms().dense_pixel_stride = 3;
  ASSERT_TRUE(WriteBundleProblem(dir.File("problem.bin"), bundle.problem).ok());
  const testing::CommandResult run =
      testing::RunBundlekit("compare " + dir.File("problem.bin") +
                            SolverConfigFiles() + " --out " + dir.File("out"));
  std::cout << run.output;
  ASSERT_EQ(run.exit_code, 0);
  const nlohmann::json json = ReadJson(dir.File("out/compare.json"));
  ASSERT_GE(json["results"].size(), 9u);
  for (const nlohmann::json& r : json["results"]) {
    const std::string name = r["config"];
    const double gap = r["relative_gap"];
    const double tolerance = r["cost_tolerance"];
    std::cout << name << " (" << r["loss"].get<std::string>()
              << "): relative gap to the CHOLMOD reference measured " << gap
              << " vs bound " << tolerance << " (compare.cost_tolerance), "
              << r["summary"]["iterations"] << " iterations, "
              << r["summary"]["time_s"] << " s\n";
    EXPECT_LE(gap, tolerance) << name;
    EXPECT_NE(r["summary"]["termination"], "failure") << name;
  }
}

TEST(CompareRegression, SyntheticSequenceKeyframesAgainstGroundTruth) {
  ASSERT_FALSE(testing::BundlekitBinary().empty());
  testing::ScopedTempDir dir;
  const testing::CommandResult run = testing::RunBundlekit(
      "compare synthetic solvers/gn_pcg.yaml solvers/gn_cholmod.yaml "
      "--frames 44 --quiet --out " +
      dir.File("out"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json json = ReadJson(dir.File("out/compare.json"));
  EXPECT_EQ(json["input_kind"], "sequence");
  ASSERT_TRUE(json["problem"]["has_ground_truth"].get<bool>());
  ASSERT_GE(json["problem"]["poses"].get<int>(), 3);
  ASSERT_EQ(json["results"].size(), 2u);
  for (const nlohmann::json& r : json["results"]) {
    const std::string name = r["config"];
    ASSERT_TRUE(r["evaluation"].contains("ate_rmse_m")) << name;
    const double ate = r["evaluation"]["ate_rmse_m"];
    const double bound = Bound("compare_synthetic_44.keyframe_ate_rmse_m");
    std::cout << "compare synthetic 44 frames, " << name
              << ": keyframe ATE RMSE (m) measured " << ate << " vs bound "
              << bound << " (compare_synthetic_44.keyframe_ate_rmse_m)\n";
    EXPECT_LE(ate, bound) << name;
    EXPECT_TRUE(r["evaluation"].contains("rpe_translation_rmse_m")) << name;
  }
  // Both start from the chained keyframe poses.
  EXPECT_EQ(json["results"][0]["summary"]["initial_cost"],
            json["results"][1]["summary"]["initial_cost"]);
}

}  // namespace
}  // namespace bundle
