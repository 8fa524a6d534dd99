// bundlekit compare end to end on a synthetic bundling problem written by the
// test: the table in every form, the plots, the reference gap, and configs
// validated before any work. Also: every embedded configs/solvers file loads.
#include <filesystem>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "libbundle/io/bundle_problem_io.h"
#include "libbundle/io/embedded_configs.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"
#include "tests/testing/synthetic_bundle.h"
#include "tests/testing/testing.h"

#ifndef BUNDLE_SOURCE_DIR
#error "BUNDLE_SOURCE_DIR must point at the repository"
#endif

namespace bundle {
namespace {

using testing::RunBundlekit;

size_t Count(const std::string& text, const std::string& what) {
  size_t count = 0;
  for (size_t pos = text.find(what); pos != std::string::npos;
       pos = text.find(what, pos + 1)) {
    ++count;
  }
  return count;
}

class CompareCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(testing::BundlekitBinary().empty())
        << "pass the bundlekit binary as argument";
    testing::SyntheticBundleOptions options;
    options.num_poses = 10;
    options.noise = 0.0005;
    problem_ = dir_.File("problem.bin");
    ASSERT_TRUE(WriteBundleProblem(
                    problem_, testing::MakeSyntheticBundle(options).problem)
                    .ok());
  }

  testing::ScopedTempDir dir_;
  std::string problem_;
};

TEST_F(CompareCommandTest, TableInEveryFormPlotsAndReport) {
  const std::string out = dir_.File("out");
  const testing::CommandResult run = RunBundlekit(
      "compare " + problem_ +
      " solvers/gn_cholmod.yaml solvers/lm_pcg.yaml configs/solvers/lbfgs.yaml"
      " --out " +
      out);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // Terminal table: header and one line per config.
  EXPECT_NE(run.output.find("config"), std::string::npos);
  EXPECT_NE(run.output.find("final_cost"), std::string::npos);
  for (const char* name : {"gn_cholmod", "lm_pcg", "lbfgs"}) {
    EXPECT_NE(run.output.find(name), std::string::npos) << name;
  }

  StatusOr<std::string> text = ReadFileToString(out + "/compare.json");
  ASSERT_TRUE(text.ok());
  const nlohmann::json json = nlohmann::json::parse(*text);
  EXPECT_EQ(json["input_kind"], "problem");
  EXPECT_EQ(json["problem"]["poses"], 10);
  ASSERT_EQ(json["results"].size(), 3u);
  EXPECT_EQ(json["results"][0]["config"], "gn_cholmod");
  EXPECT_EQ(json["results"][0]["linear_solver"], "cholmod");
  EXPECT_EQ(json["results"][2]["solver"], "lbfgs");
  EXPECT_EQ(json["results"][2]["linear_solver"], "-");
  const double initial = json["results"][0]["summary"]["initial_cost"];
  for (const nlohmann::json& r : json["results"]) {
    // Same start for every config.
    EXPECT_EQ(r["summary"]["initial_cost"].get<double>(), initial);
    EXPECT_LT(r["summary"]["final_cost"].get<double>(), initial);
    EXPECT_GT(r["summary"]["per_iteration"].size(), 1u);
    EXPECT_TRUE(r.contains("reference_cost"));
  }
  // The CHOLMOD config reaches the reference.
  EXPECT_LT(std::abs(json["results"][0]["relative_gap"].get<double>()), 1e-6);
  EXPECT_EQ(json["results"][1]["summary"]["linear_iterations"].get<int>() > 0,
            true);

  StatusOr<std::string> csv = ReadFileToString(out + "/compare.csv");
  ASSERT_TRUE(csv.ok());
  const std::vector<std::string> lines = Split(Trim(*csv), '\n');
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].rfind("config,solver,linear,loss,termination,iterations,"
                           "linear_its,initial_cost,final_cost,reference_cost,"
                           "relative_gap,tolerance,time_s",
                           0),
            0u)
      << lines[0];
  EXPECT_EQ(lines[1].rfind("gn_cholmod,gauss_newton,cholmod,problem,", 0), 0u)
      << lines[1];
  StatusOr<std::string> md = ReadFileToString(out + "/compare.md");
  ASSERT_TRUE(md.ok());
  EXPECT_EQ(Count(*md, "\n"), 5u);
  EXPECT_NE(md->find("| lm_pcg | levenberg_marquardt | pcg |"),
            std::string::npos)
      << *md;

  for (const char* plot : {"/cost_vs_iteration.svg", "/cost_vs_time.svg"}) {
    StatusOr<std::string> svg = ReadFileToString(out + plot);
    ASSERT_TRUE(svg.ok()) << plot;
    EXPECT_EQ(Count(*svg, "<polyline"), 3u) << plot;
    EXPECT_EQ(svg->find("nan"), std::string::npos);
  }
  for (const char* name : {"gn_cholmod", "lm_pcg", "lbfgs"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/poses/" + name + ".txt"));
  }
  EXPECT_TRUE(std::filesystem::exists(out + "/problem.bin"));
  StatusOr<std::string> html = ReadFileToString(out + "/report.html");
  ASSERT_TRUE(html.ok());
  EXPECT_EQ(Count(*html, "<svg xmlns"), 3u);  // 2 convergence + time bars
  EXPECT_NE(html->find("<td>lbfgs</td>"), std::string::npos);
}

TEST_F(CompareCommandTest, InvalidConfigStopsBeforeAnyWork) {
  const std::string bad = dir_.File("bad_linear.yaml");
  testing::WriteTextFile(bad, "solver:\n  type: gauss_newton\n  linear: qr\n");
  const std::string out = dir_.File("out");
  testing::CommandResult run =
      RunBundlekit("compare " + problem_ + " solvers/gn_cholmod.yaml " + bad +
                   " --out " + out);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("bad_linear.yaml"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("solver.linear = 'qr'; must be one of pcg, "
                            "cholmod, dense"),
            std::string::npos)
      << run.output;
  EXPECT_FALSE(std::filesystem::exists(out)) << "work was done";

  const std::string tolerance = dir_.File("tolerance.yaml");
  testing::WriteTextFile(tolerance, "compare:\n  cost_tolerance: -1\n");
  run = RunBundlekit("compare " + problem_ + " " + tolerance + " --out " + out);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("compare.cost_tolerance = -1; must be >= 0"),
            std::string::npos)
      << run.output;

  // Two configs with the same name.
  run = RunBundlekit("compare " + problem_ +
                     " solvers/gn_pcg.yaml configs/solvers/gn_pcg.yaml --out " +
                     out);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("names must be unique"), std::string::npos)
      << run.output;
  run = RunBundlekit("compare " + problem_ + " --out " + out);
  EXPECT_EQ(run.exit_code, 2) << run.output;
  run = RunBundlekit("compare " + dir_.File("missing") +
                     " solvers/gn_pcg.yaml --out " + out);
  EXPECT_EQ(run.exit_code, 1) << run.output;
}

// configs/solvers/*.yaml are embedded, and each one loads and validates.
TEST(SolverConfigs, EveryFileIsEmbeddedAndValid) {
  ASSERT_FALSE(testing::BundlekitBinary().empty());
  std::set<std::string> on_disk;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::string(BUNDLE_SOURCE_DIR) + "/configs/solvers")) {
    if (entry.path().extension() == ".yaml") {
      on_disk.insert("solvers/" + entry.path().filename().string());
    }
  }
  const std::vector<std::string> embedded = ListEmbeddedConfigs("solvers");
  EXPECT_EQ(std::set<std::string>(embedded.begin(), embedded.end()), on_disk);
  for (const char* required :
       {"gn_pcg", "lm_pcg", "gn_cholmod", "lbfgs", "ceres_lm_sparse",
        "ceres_dogleg", "huber", "cauchy", "tukey"}) {
    EXPECT_TRUE(on_disk.count(std::string("solvers/") + required + ".yaml"))
        << required;
  }
  std::string all;
  for (const std::string& name : embedded) {
    const testing::CommandResult run =
        RunBundlekit("compare synthetic " + name + " --dry-run");
    EXPECT_EQ(run.exit_code, 0) << name << ": " << run.output;
    // Every file says what it is in a comment.
    const EmbeddedConfigFile* file = FindEmbeddedConfig(name);
    ASSERT_NE(file, nullptr);
    EXPECT_EQ(file->contents.substr(0, 2), "# ") << name;
    all += " " + name;
  }
  const testing::CommandResult run =
      RunBundlekit("compare synthetic" + all + " --dry-run");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(Count(run.output, "\nconfig "), embedded.size()) << run.output;
}

}  // namespace
}  // namespace bundle
