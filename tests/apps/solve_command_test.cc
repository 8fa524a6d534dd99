// bundlekit solve end to end on a synthetic bundling problem with known
// poses (tests/testing/synthetic_bundle.h) written by the test.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "libbundle/io/bundle_problem_io.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/file_util.h"
#include "tests/testing/synthetic_bundle.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::RunBundlekit;

class SolveCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(testing::BundlekitBinary().empty())
        << "pass the bundlekit binary as argument";
    testing::SyntheticBundleOptions options;
    options.num_poses = 12;
    options.noise = 0.0005;
    bundle_ = testing::MakeSyntheticBundle(options);
    problem_ = dir_.File("problem.bin");
    ASSERT_TRUE(WriteBundleProblem(problem_, bundle_.problem).ok());
  }

  testing::ScopedTempDir dir_;
  testing::SyntheticBundle bundle_;
  std::string problem_;
};

TEST_F(SolveCommandTest, WritesPosesSummaryAndReport) {
  const std::string out = dir_.File("out");
  const testing::CommandResult run = RunBundlekit(
      "solve " + problem_ + " --config solvers/gn_cholmod.yaml --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("gn_cholmod: "), std::string::npos) << run.output;

  StatusOr<Trajectory> poses = ReadTumTrajectory(out + "/poses.txt");
  ASSERT_TRUE(poses.ok()) << poses.status().message();
  ASSERT_EQ(poses->size(), 12u);
  std::vector<Pose3d> solved;
  for (size_t i = 0; i < poses->size(); ++i) {
    EXPECT_EQ((*poses)[i].timestamp, static_cast<double>(i));
    solved.push_back((*poses)[i].world_from_cam);
  }
  // Pose 0 is the gauge (exact); the others land near the truth.
  EXPECT_LT(testing::MaxPositionError(solved, bundle_.truth), 0.005);
  EXPECT_LT(testing::MaxPositionError(bundle_.problem.Poses(), bundle_.truth),
            1.0);

  StatusOr<std::string> text = ReadFileToString(out + "/summary.json");
  ASSERT_TRUE(text.ok());
  const nlohmann::json json = nlohmann::json::parse(*text);
  EXPECT_EQ(json["problem_size"]["poses"], 12);
  EXPECT_EQ(json["config"]["name"], "gn_cholmod");
  EXPECT_EQ(json["summary"]["solver"], "gauss_newton/cholmod");
  EXPECT_EQ(json["summary"]["termination"], "CONVERGENCE");
  const int iterations = json["summary"]["iterations"];
  ASSERT_EQ(json["summary"]["per_iteration"].size(),
            static_cast<size_t>(iterations + 1));
  EXPECT_EQ(json["summary"]["per_iteration"][0]["cost"],
            json["summary"]["initial_cost"]);
  EXPECT_LT(json["summary"]["final_cost"].get<double>(),
            1e-3 * json["summary"]["initial_cost"].get<double>());

  StatusOr<std::string> html = ReadFileToString(out + "/report.html");
  ASSERT_TRUE(html.ok());
  EXPECT_NE(html->find("Cost vs iteration"), std::string::npos);
  EXPECT_NE(html->find("<svg"), std::string::npos);
}

TEST_F(SolveCommandTest, ConfigFileAndOverrides) {
  const std::string config = dir_.File("my_lm.yaml");
  testing::WriteTextFile(config,
                         "solver:\n  type: levenberg_marquardt\n  linear: "
                         "dense\ncompare:\n  name: mine\n");
  const std::string out = dir_.File("lm");
  const testing::CommandResult run =
      RunBundlekit("solve " + problem_ + " --config " + config +
                   " --set solver.max_iterations=2 --out " + out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  StatusOr<std::string> text = ReadFileToString(out + "/summary.json");
  ASSERT_TRUE(text.ok());
  const nlohmann::json json = nlohmann::json::parse(*text);
  EXPECT_EQ(json["config"]["name"], "mine");
  EXPECT_EQ(json["summary"]["solver"], "levenberg_marquardt/dense");
  EXPECT_LE(json["summary"]["iterations"].get<int>(), 2);
}

TEST_F(SolveCommandTest, BadConfigIsExitTwoNamingKeyAndAllowedValues) {
  const std::string out = dir_.File("bad");
  testing::CommandResult run = RunBundlekit(
      "solve " + problem_ + " --set solver.type=newtonian --out " + out);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("solver.type = 'newtonian'; must be one of "
                            "gauss_newton, levenberg_marquardt, lbfgs, "
                            "ceres"),
            std::string::npos)
      << run.output;
  EXPECT_FALSE(std::filesystem::exists(out));

  const std::string typo = dir_.File("typo.yaml");
  testing::WriteTextFile(typo, "solver:\n  max_iteration: 3\n");
  run =
      RunBundlekit("solve " + problem_ + " --config " + typo + " --out " + out);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("solver.max_iteration"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("typo.yaml"), std::string::npos) << run.output;

  run = RunBundlekit("solve " + problem_ +
                     " --set solver.max_iterations=0 --out " + out);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("solver.max_iterations = 0"), std::string::npos)
      << run.output;

  run = RunBundlekit("solve " + problem_ + " --config nonexistent.yaml --out " +
                     out);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("nonexistent.yaml"), std::string::npos)
      << run.output;
}

TEST_F(SolveCommandTest, MissingOrCorruptProblemIsExitOne) {
  testing::CommandResult run = RunBundlekit("solve " + dir_.File("none.bin") +
                                            " --out " + dir_.File("o"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  StatusOr<std::string> bytes = ReadFileToString(problem_);
  ASSERT_TRUE(bytes.ok());
  const std::string cut = dir_.File("cut.bin");
  testing::WriteTextFile(cut, bytes->substr(0, bytes->size() / 2));
  run = RunBundlekit("solve " + cut + " --out " + dir_.File("o"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("cut.bin"), std::string::npos) << run.output;
  run = RunBundlekit("solve " + problem_);
  EXPECT_EQ(run.exit_code, 2) << run.output;
}

}  // namespace
}  // namespace bundle
