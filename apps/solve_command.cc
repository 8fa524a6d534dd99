// bundlekit solve: one saved bundling problem (BundleProblem's file format,
// `bundlekit reconstruct --save-problem`) solved with one solver config
// (configs/solvers/*.yaml, apps/solver_config.h). Writes, atomically,
//   DIR/poses.txt     TUM lines "index tx ty tz qx qy qz qw" (world_from_cam;
//                     the file format has no timestamps, so the pose index
//                     takes the timestamp's place)
//   DIR/summary.json  problem size, config, solver summary with the cost,
//                     gradient, step, linear iterations and time of every
//                     iteration
//   DIR/report.html   the same as a page with convergence plots
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/solver_config.h"
#include "apps/third_party_log.h"
#include "libbundle/bundling/problem/bundle_problem.h"
#include "libbundle/eval/html_report.h"
#include "libbundle/io/bundle_problem_io.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"
#include "solvers/solver.h"

namespace bundle {
namespace {

using Json = nlohmann::ordered_json;

struct SolveArgs {
  std::string problem;
  std::string config = "solvers/gn_pcg.yaml";
  std::vector<std::string> sets;
  std::string out;
  bool quiet = false;
};

Json ProblemJson(const BundleProblem& problem) {
  int constant = 0;
  for (int i = 0; i < problem.NumPoses(); ++i)
    constant += problem.IsConstant(i);
  Json j;
  j["poses"] = problem.NumPoses();
  j["constant_poses"] = constant;
  j["sparse_correspondences"] = problem.sparse().size();
  j["dense_frames"] = problem.dense_frames().size();
  j["dense_pairs"] = problem.dense_pairs().size();
  j["sparse_weight"] = problem.terms().sparse_weight;
  j["depth_weight"] = problem.terms().depth_weight;
  j["color_weight"] = problem.terms().color_weight;
  return j;
}

// summary.json: problem, problem_size, config, summary.
Json SummaryJson(const std::string& path, const BundleProblem& problem,
                 const SolverConfig& config, const SolverSummary& summary) {
  Json json;
  json["problem"] = path;
  json["problem_size"] = ProblemJson(problem);
  json["config"] = {{"name", config.name},
                    {"source", config.source},
                    {"solver", config.solver.Name()}};
  json["summary"] = SolverSummaryJson(summary, true);
  return json;
}

// report.html: the problem, the solver's outcome, convergence plots and a
// table of the iterations.
HtmlReport SolveReport(const Json& json, const SolverConfig& config,
                       const SolverSummary& summary) {
  const std::string path = json["problem"].get<std::string>();
  HtmlReport report("bundlekit solve: " + path);
  report.AddSection("Problem");
  const Json& size = json["problem_size"];
  report.AddKeyValues(
      {{"file", path},
       {"poses (constant)",
        size["poses"].dump() + " (" + size["constant_poses"].dump() + ")"},
       {"sparse correspondences", size["sparse_correspondences"].dump()},
       {"dense frames / pairs",
        size["dense_frames"].dump() + " / " + size["dense_pairs"].dump()}});
  report.AddSection("Solver");
  report.AddKeyValues(
      {{"config", config.name + " (" + config.source + ")"},
       {"solver", summary.solver},
       {"termination", std::string(TerminationTypeName(summary.termination)) +
                           ": " + summary.message},
       {"iterations (linear)",
        std::to_string(summary.iterations) + " (" +
            std::to_string(summary.total_linear_iterations) + ")"},
       {"initial cost", FormatDouble(summary.initial_cost, 9)},
       {"final cost", FormatDouble(summary.final_cost, 9)},
       {"time [s]", FormatDouble(summary.total_time_s, 4)}});
  report.AddSection("Convergence");
  for (const bool by_time : {false, true}) {
    LineChartOptions options;
    options.title = by_time ? "Cost vs time" : "Cost vs iteration";
    options.x_label = by_time ? "time [s]" : "iteration";
    options.y_label = "cost";
    options.log_y = true;
    report.AddLineChart({ConvergenceSeries(config.name, summary, by_time)},
                        options);
  }
  std::vector<std::vector<std::string>> rows;
  for (const IterationSummary& it : summary.per_iteration) {
    rows.push_back(
        {std::to_string(it.iteration), FormatDouble(it.cost, 9),
         FormatDouble(it.gradient_max_norm, 3), FormatDouble(it.step_norm, 3),
         it.step_accepted ? "yes" : "no", std::to_string(it.linear_iterations),
         FormatDouble(it.cumulative_time_s, 4)});
  }
  report.AddTable({"iteration", "cost", "max |gradient|", "|step|", "accepted",
                   "linear iterations", "time [s]"},
                  rows);
  return report;
}

Status RunSolve(const SolveArgs& args) {
  // Config first: a bad config stops before the problem is read.
  StatusOr<SolverConfig> config = LoadSolverConfig(args.config, args.sets);
  if (!config.ok()) return config.status();
  StatusOr<BundleProblem> problem = ReadBundleProblem(args.problem);
  if (!problem.ok()) return problem.status();
  BUNDLE_RETURN_IF_ERROR(problem->CheckConsistency());
  BUNDLE_RETURN_IF_ERROR(CreateDirectories(args.out));

  StatusOr<std::unique_ptr<NllsSolver>> solver = CreateSolver(config->solver);
  if (!solver.ok()) return solver.status();
  NllsProblem nlls = problem->BuildNllsProblem();
  const SolverSummary summary = (*solver)->Solve(&nlls);
  if (!args.quiet) {
    std::cout << config->name << ": " << summary.BriefReport() << "\n";
  }

  Trajectory poses;
  for (int i = 0; i < problem->NumPoses(); ++i) {
    poses.push_back({static_cast<double>(i), problem->pose(i), true});
  }
  BUNDLE_RETURN_IF_ERROR(
      WriteTumTrajectory(JoinPath(args.out, "poses.txt"), poses));
  const Json json = SummaryJson(args.problem, *problem, *config, summary);
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(args.out, "summary.json"),
                                             json.dump(2) + "\n"));
  BUNDLE_RETURN_IF_ERROR(SolveReport(json, *config, summary)
                             .Write(JoinPath(args.out, "report.html")));
  if (!summary.IsSolutionUsable()) {
    return DataError("solver " + summary.solver +
                     " failed: " + summary.message);
  }
  return Status::Ok();
}

}  // namespace

void AddSolveCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand(
      "solve",
      "Solve a saved bundling problem (reconstruct --save-problem) with one "
      "solver config: poses.txt, summary.json, report.html");
  auto args = std::make_shared<SolveArgs>();
  sub->add_option("problem", args->problem, "Problem file (BundleProblem)")
      ->required();
  sub->add_option("--config", args->config,
                  "Solver config: a YAML file or an embedded one such as "
                  "solvers/gn_cholmod.yaml")
      ->capture_default_str();
  sub->add_option("--set", args->sets,
                  "Override a key of the config: solver.key=value")
      ->take_all();
  sub->add_option("--out", args->out, "Output folder")
      ->check(OutputFolder())
      ->required();
  sub->add_flag("--quiet", args->quiet, "No summary line");
  AddVerboseFlag(sub);
  sub->callback([args, exit_code] {
    *exit_code = ReportStatus("solve", RunSolve(*args));
  });
}

}  // namespace bundle
