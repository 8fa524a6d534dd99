// ComparisonController on a synthetic bundling problem: every config from
// the same start, one reference per distinct loss, the gap and flag of each
// row, the table's columns and compare.json's keys (ToJson), and the text
// tables of comparison_report.h.
#include "libbundle/controllers/comparison_controller.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/controllers/comparison_report.h"
#include "tests/testing/synthetic_bundle.h"

namespace bundle {
namespace {

ComparisonProblem SmallProblem(bool with_ground_truth) {
  testing::SyntheticBundleOptions options;
  options.num_poses = 8;
  testing::SyntheticBundle bundle = testing::MakeSyntheticBundle(options);
  ComparisonProblem p;
  p.source = "synthetic bundle";
  p.problem = std::move(bundle.problem);
  p.initial = p.problem.Poses();
  for (int i = 0; i < p.problem.NumPoses(); ++i) {
    p.timestamps.push_back(i);
    p.ground_truth.push_back(
        {static_cast<double>(i), bundle.truth[i], with_ground_truth});
  }
  p.has_ground_truth = with_ground_truth;
  return p;
}

SolverConfig Config(const std::string& name, SolverType type,
                    LinearSolverType linear) {
  SolverConfig config;
  config.name = name;
  config.source = name + ".yaml";
  config.solver.type = type;
  config.solver.linear = linear;
  config.cost_tolerance = 1e-3;
  return config;
}

std::vector<SolverConfig> TwoConfigs() {
  return {
      Config("gn_dense", SolverType::kGaussNewton, LinearSolverType::kDense),
      Config("lm_cholmod", SolverType::kLevenbergMarquardt,
             LinearSolverType::kCholmod)};
}

std::vector<std::string> Keys(const nlohmann::ordered_json& j) {
  std::vector<std::string> keys;
  for (const auto& [key, value] : j.items()) keys.push_back(key);
  return keys;
}

TEST(ComparisonController, SolvesEveryConfigFromTheSameStart) {
  const ComparisonProblem problem = SmallProblem(true);
  const ComparisonResult result =
      ComparisonController(true).Run(problem, TwoConfigs(), nullptr);
  ASSERT_EQ(result.rows.size(), 2u);
  // One loss (the problem's own) among the configs: one reference.
  ASSERT_EQ(result.references.size(), 1u);
  for (const ComparisonRow& row : result.rows) {
    EXPECT_EQ(row.reference, 0);
    EXPECT_DOUBLE_EQ(row.summary.initial_cost,
                     result.rows[0].summary.initial_cost);
    EXPECT_LT(row.summary.final_cost, row.summary.initial_cost);
    EXPECT_TRUE(row.errors.ate_ok);
    EXPECT_LT(std::abs(result.RelativeGap(row)), 1e-3) << row.config.name;
    EXPECT_EQ(result.FlagReason(row), "");
  }
  EXPECT_EQ(result.NumFlagged(), 0);
  // The problem is left at its start.
  EXPECT_EQ(result.problem.problem.Poses()[1].translation(),
            problem.initial[1].translation());
}

TEST(ComparisonController, TableColumnsFollowReferenceAndGroundTruth) {
  const ComparisonResult with_all =
      ComparisonController(true).Run(SmallProblem(true), TwoConfigs(), nullptr);
  EXPECT_EQ(
      with_all.TableHeader(),
      std::vector<std::string>(
          {"config", "solver", "linear", "loss", "termination", "iterations",
           "linear_its", "initial_cost", "final_cost", "reference_cost",
           "relative_gap", "tolerance", "time_s", "ate_rmse_m",
           "rpe_trans_rmse_m", "rpe_rot_rmse_deg", "flag"}));
  const ComparisonResult bare = ComparisonController(false).Run(
      SmallProblem(false), TwoConfigs(), nullptr);
  EXPECT_EQ(bare.TableHeader(),
            std::vector<std::string>({"config", "solver", "linear", "loss",
                                      "termination", "iterations", "linear_its",
                                      "initial_cost", "final_cost", "time_s"}));
  for (const auto& row : bare.TableCells()) {
    EXPECT_EQ(row.size(), bare.TableHeader().size());
  }
  EXPECT_EQ(bare.TableCells()[0][0], "gn_dense");
  EXPECT_EQ(bare.TableCells()[1][2], "cholmod");
}

TEST(ComparisonController, ToJsonIsCompareJson) {
  const ComparisonResult result =
      ComparisonController(true).Run(SmallProblem(true), TwoConfigs(), nullptr);
  const nlohmann::ordered_json json = result.ToJson();
  EXPECT_EQ(Keys(json), std::vector<std::string>(
                            {"input", "input_kind", "problem", "bundling_s",
                             "initial", "references", "results"}));
  EXPECT_EQ(json["input"], "synthetic bundle");
  EXPECT_EQ(json["input_kind"], "sequence");
  EXPECT_EQ(Keys(json["problem"]),
            std::vector<std::string>({"poses", "sparse_correspondences",
                                      "dense_pairs", "has_ground_truth"}));
  EXPECT_EQ(Keys(json["initial"]),
            std::vector<std::string>({"ate_rmse_m", "ate_max_m", "ate_matched",
                                      "rpe_translation_rmse_m",
                                      "rpe_rotation_rmse_deg", "rpe_pairs"}));
  ASSERT_EQ(json["references"].size(), 1u);
  EXPECT_EQ(
      Keys(json["references"][0]),
      std::vector<std::string>(
          {"loss", "converged", "cost", "gradient_max_norm",
           "smooth_gradient_max_norm", "fixed_point", "frozen_optimum_cost",
           "association_resolution", "rows_switching_at_frozen_optimum",
           "live_cost", "live_iterations", "live_termination", "frozen_rounds",
           "association_changes", "dense_rows", "time_s", "message"}));
  ASSERT_EQ(json["results"].size(), 2u);
  EXPECT_EQ(Keys(json["results"][0]),
            std::vector<std::string>({"config", "source", "solver",
                                      "linear_solver", "loss", "cost_tolerance",
                                      "reference_cost", "relative_gap",
                                      "within_tolerance", "reference_converged",
                                      "flag", "summary", "evaluation"}));
  EXPECT_EQ(json["results"][1]["config"], "lm_cholmod");
}

TEST(ComparisonReport, TextTables) {
  const std::vector<std::string> header = {"name", "value", "note"};
  const std::vector<std::vector<std::string>> rows = {{"a", "1", "x|y"},
                                                      {"bb", "22", "p,\"q\""}};
  EXPECT_EQ(TerminalTable(header, rows),
            "name  value  note \n"
            "a     1      x|y  \n"
            "bb    22     p,\"q\"\n");
  EXPECT_EQ(MarkdownTable(header, rows),
            "| name | value | note |\n"
            "|---|---|---:|\n"
            "| a | 1 | x\\|y |\n"
            "| bb | 22 | p,\"q\" |\n");
  EXPECT_EQ(CsvTable(header, rows),
            "name,value,note\n"
            "a,1,x|y\n"
            "bb,22,\"p,\"\"q\"\"\"\n");
}

}  // namespace
}  // namespace bundle
