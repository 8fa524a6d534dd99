// bundlekit nist: fits NIST StRD nonlinear regression problems with one of
// the solvers and scores them by the log relative error (solvers/nist/nist.h).
//   bundlekit nist FILE.dat... [--solver lm|gn|lbfgs|ceres|gd|newton|bfgs]
//                              [--derivatives numeric|auto|symbolic]
//                              [--config FILE] [--set solver.key=value]...
// The config's solver.* keys map to SolverOptions fields
// (solvers/solver_options.h); they apply on top of the NIST defaults of the
// chosen solver.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/pipeline_config.h"
#include "apps/third_party_log.h"
#include "libbundle/io/config.h"
#include "solvers/nist/nist.h"
#include "solvers/solver_options.h"

namespace bundle {
namespace {

struct NistArgs {
  std::vector<std::string> files;
  std::string solver = "lm";
  std::string derivatives = "auto";
  std::string config;
  std::vector<std::string> overrides;
};

Status BuildOptions(const NistArgs& args, SolverOptions* options) {
  SolverType type;
  if (args.solver == "lm") {
    type = SolverType::kLevenbergMarquardt;
  } else if (args.solver == "gn") {
    type = SolverType::kGaussNewton;
  } else if (args.solver == "lbfgs") {
    type = SolverType::kLbfgs;
  } else if (args.solver == "ceres") {
    type = SolverType::kCeres;
  } else if (args.solver == "gd") {
    type = SolverType::kGradientDescent;
  } else if (args.solver == "newton") {
    type = SolverType::kNewton;
  } else if (args.solver == "bfgs") {
    type = SolverType::kBfgs;
  } else {
    return InvalidArgument(
        "--solver = '" + args.solver +
        "'; allowed values: lm | gn | lbfgs | ceres | gd | newton | bfgs");
  }
  *options = NistSolverOptions(type);
  Config config;
  if (!args.config.empty()) BUNDLE_RETURN_IF_ERROR(config.AddFile(args.config));
  BUNDLE_RETURN_IF_ERROR(config.ApplyOverrides(args.overrides));
  BUNDLE_RETURN_IF_ERROR(ReadSolverSection(config.Section(""), options));
  BUNDLE_RETURN_IF_ERROR(config.CheckAllConsumed());
  return ValidateOptions(*options);
}

Status RunNist(const NistArgs& args) {
  SolverOptions options;
  BUNDLE_RETURN_IF_ERROR(BuildOptions(args, &options));
  NistDerivatives derivatives;
  if (!ParseNistDerivatives(args.derivatives, &derivatives)) {
    return InvalidArgument("--derivatives = '" + args.derivatives +
                           "'; allowed values: numeric | auto | symbolic");
  }
  std::vector<NistProblem> problems;
  for (const std::string& file : args.files) {
    StatusOr<NistProblem> problem = ReadNistProblem(file);
    if (!problem.ok()) return problem.status();
    problems.push_back(std::move(problem).value());
  }
  std::printf("solver %s, %s derivatives\n", options.Name().c_str(),
              NistDerivativesName(derivatives));
  std::printf("%-10s %5s %6s %18s %18s %7s  %s\n", "problem", "start", "iters",
              "RSS", "certified RSS", "min LRE", "result");
  int solved = 0;
  int total = 0;
  for (const NistProblem& problem : problems) {
    for (int start = 1; start <= static_cast<int>(problem.starts.size());
         ++start) {
      const NistFit fit = FitNistProblem(problem, start, options, derivatives);
      ++total;
      solved += fit.solved ? 1 : 0;
      std::printf("%-10s %5d %6d %18.10e %18.10e %7.2f  %s (%s)\n",
                  problem.name.c_str(), start, fit.summary.iterations, fit.rss,
                  problem.certified_rss, fit.min_lre,
                  fit.solved ? "solved" : "not solved",
                  TerminationTypeName(fit.summary.termination));
    }
  }
  std::printf("solved %d of %d", solved, total);
  if (NumThirdPartyMessages() > 0) {
    std::printf("; %lld solver library warning(s)",
                static_cast<long long>(NumThirdPartyMessages()));
  }
  std::printf("\n");
  std::fflush(stdout);
  return Status::Ok();
}

}  // namespace

void AddNistCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand(
      "nist",
      "Fit NIST StRD nonlinear regression files from both starts and report "
      "RSS and the log relative error (solved: min LRE >= 4)");
  auto args = std::make_shared<NistArgs>();
  sub->add_option("files", args->files, "NIST StRD .dat files")->required();
  sub->add_option("--solver", args->solver,
                  "lm | gn | lbfgs | ceres | gd (gradient descent) | newton | "
                  "bfgs")
      ->capture_default_str();
  sub->add_option("--derivatives", args->derivatives,
                  "Jacobians by numeric (Ridders) | auto (jets) | symbolic "
                  "(differentiated model)")
      ->capture_default_str();
  sub->add_option("--config", args->config,
                  "YAML with solver.* keys (solvers/solver_options.h)")
      ->check(ReadableFile());
  sub->add_option("--set", args->overrides,
                  "Override a key, e.g. --set solver.max_iterations=200");
  AddVerboseFlag(sub);
  sub->callback(
      [args, exit_code] { *exit_code = ReportStatus("nist", RunNist(*args)); });
}

}  // namespace bundle
