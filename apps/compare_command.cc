// bundlekit compare: one bundling problem solved with every solver config
// from the same start (DESIGN.md job 2).
//   bundlekit compare (SEQUENCE | PROBLEM | synthetic) CONFIG... --out DIR
// SEQUENCE: the bundling pipeline runs once (configs/default.yaml or
// --pipeline-config, --set) and its global keyframe problem is taken with
// the keyframes' INITIAL (chained) poses, its final correspondences and
// dense pairs; "synthetic" does the same on the built-in scene. PROBLEM: a
// BundleProblem file (reconstruct --save-problem), its poses as the start.
//
// Every config is loaded and validated before any work (apps/
// solver_config.h; exit 2 naming the file, key and allowed values). The
// solves are libbundle/controllers/comparison_controller.h's: a reference
// solve for every distinct robust loss among the configs, so each row has
// the gap of its final cost to an optimum of the same energy; a row whose
// |gap| exceeds its config's compare.cost_tolerance is flagged, with the
// reason. Outputs (atomic): problem.bin (the problem at its start, before
// the solves), then the table (also printed) and the files of
// libbundle/controllers/comparison_report.h (compare.json/.csv/.md,
// convergence plots, poses/<config>.txt, report.html).
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/pipeline_config.h"
#include "apps/sequence_options.h"
#include "apps/solver_config.h"
#include "apps/third_party_log.h"
#include "libbundle/controllers/comparison_controller.h"
#include "libbundle/controllers/comparison_report.h"
#include "libbundle/io/bundle_problem_io.h"
#include "libbundle/io/sequence.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

struct CompareArgs {
  std::string input;
  std::vector<std::string> configs;
  std::string out;
  std::string pipeline_config;
  std::vector<std::string> sets;
  // --format, --camera, --depth-scale, --groundtruth, --associations,
  // --association (apps/sequence_options.h) for a SEQUENCE.
  SequenceOptions sequence_options;
  int frames = 0;
  int threads = 0;
  bool no_reference = false;
  bool dry_run = false;
  bool quiet = false;
};

// The pipeline options for a SEQUENCE or the synthetic scene, checked before
// any work.
Status LoadPipeline(const CompareArgs& args, PipelineOptions* options) {
  StatusOr<CommandConfig> config =
      LoadCommandConfig(args.pipeline_config, args.sets);
  if (!config.ok()) return config.status();
  *options = config->pipeline;
  options->bundling.num_threads = args.threads;
  options->synth.num_threads = args.threads;
  if (args.frames > 0 && args.input == "synthetic") {
    options->synth.num_frames = args.frames;
  }
  return ValidateOptions(*options);
}

// Every solver config, loaded and validated (unique names), --threads
// applied.
StatusOr<std::vector<SolverConfig>> LoadConfigs(const CompareArgs& args) {
  if (args.configs.empty()) {
    return InvalidArgument(
        "no solver config given; e.g. configs/solvers/*.yaml or "
        "solvers/gn_pcg.yaml (embedded)");
  }
  std::vector<SolverConfig> configs;
  std::set<std::string> names;
  for (const std::string& path : args.configs) {
    StatusOr<SolverConfig> config = LoadSolverConfig(path);
    if (!config.ok()) {
      return config.status().code() == StatusCode::kInvalidArgument
                 ? config.status()
                 : InvalidArgument(config.status().message());
    }
    if (!names.insert(config->name).second) {
      return InvalidArgument(config->source + ": compare.name '" +
                             config->name +
                             "' is used by an earlier config; names must be "
                             "unique");
    }
    if (args.threads > 0) config->solver.num_threads = args.threads;
    configs.push_back(std::move(*config));
  }
  return configs;
}

void PrintDryRun(const CompareArgs& args, bool from_file,
                 const std::vector<SolverConfig>& configs) {
  std::cout << "input: " << args.input
            << (from_file ? " (problem file)" : " (sequence)") << "\n";
  for (const SolverConfig& c : configs) {
    std::cout << "config " << c.name << ": " << c.solver.Name() << ", loss "
              << LossName(c.solver) << ", cost_tolerance "
              << FormatDouble(c.cost_tolerance, 3) << " (" << c.source << ")\n";
  }
}

// The problem of a SEQUENCE ("synthetic": the built-in scene) or a problem
// file.
StatusOr<ComparisonProblem> BuildProblem(const CompareArgs& args,
                                         bool from_file,
                                         const PipelineOptions& options) {
  if (from_file) return ReadComparisonProblem(args.input);
  std::unique_ptr<SequenceReader> reader;
  if (args.input == "synthetic" && !std::filesystem::exists(args.input)) {
    StatusOr<std::unique_ptr<SyntheticSequence>> s =
        SyntheticSequence::Create(options.synth);
    if (!s.ok()) return s.status();
    reader = std::move(*s);
  } else {
    StatusOr<std::unique_ptr<SequenceReader>> r =
        OpenSequence(args.input, args.sequence_options);
    if (!r.ok()) return r.status();
    reader = std::move(*r);
  }
  BundlingRunOptions run;
  run.max_frames = args.frames;
  run.show_progress = !args.quiet;
  return BuildComparisonProblem(*reader, options.bundling, run, args.input);
}

// The solves' progress lines on stderr (unless --quiet).
class CompareMessages : public ComparisonObserver {
 public:
  explicit CompareMessages(bool quiet) : quiet_(quiet) {}
  void OnReference(const ComparisonReference& reference) override {
    if (quiet_) return;
    std::cerr << "bundlekit compare: reference (loss " << reference.loss
              << "): " << reference.summary.message << "\n";
  }
  void OnSolved(const ComparisonRow& row) override {
    if (quiet_) return;
    std::cerr << "bundlekit compare: " << row.config.name << ": "
              << row.summary.BriefReport() << "\n";
  }

 private:
  const bool quiet_;
};

void PrintTable(const ComparisonResult& result) {
  std::cout << TerminalTable(result.TableHeader(), result.TableCells());
  if (result.with_reference) {
    std::cout << result.NumFlagged() << " of " << result.rows.size()
              << " config(s) flagged: |relative_gap| above "
                 "compare.cost_tolerance\n";
  }
}

Status RunCompare(const CompareArgs& args) {
  StatusOr<std::vector<SolverConfig>> configs = LoadConfigs(args);
  if (!configs.ok()) return configs.status();
  const bool from_file = IsBundleProblemFile(args.input);
  PipelineOptions pipeline;
  if (!from_file) {
    BUNDLE_RETURN_IF_ERROR(LoadPipeline(args, &pipeline));
  } else if (!args.sets.empty() || !args.pipeline_config.empty()) {
    return InvalidArgument("--pipeline-config and --set apply to a SEQUENCE; " +
                           args.input + " is a problem file");
  }
  if (args.dry_run) {
    PrintDryRun(args, from_file, *configs);
    return Status::Ok();
  }
  StatusOr<ComparisonProblem> problem = BuildProblem(args, from_file, pipeline);
  if (!problem.ok()) return problem.status();
  BUNDLE_RETURN_IF_ERROR(problem->problem.CheckConsistency());
  BUNDLE_RETURN_IF_ERROR(CreateDirectories(JoinPath(args.out, "poses")));
  for (int i = 0; i < problem->problem.NumPoses(); ++i) {
    problem->problem.SetPose(i, problem->initial[i]);
  }
  BUNDLE_RETURN_IF_ERROR(
      WriteBundleProblem(JoinPath(args.out, "problem.bin"), problem->problem));
  CompareMessages messages(args.quiet);
  const ComparisonResult result =
      ComparisonController(!args.no_reference)
          .Run(std::move(*problem), *configs, &messages);
  if (!args.quiet) PrintTable(result);
  return WriteComparisonFiles(result, args.out);
}

}  // namespace

void AddCompareCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand(
      "compare",
      "Solve one bundling problem with every solver config from the same "
      "start: table (terminal, compare.md/.csv/.json), convergence plots, "
      "report.html");
  auto args = std::make_shared<CompareArgs>();
  sub->add_option("input", args->input,
                  "Sequence (the pipeline builds the global keyframe "
                  "problem), a problem file (reconstruct --save-problem), or "
                  "'synthetic' (the built-in scene)")
      ->required();
  sub->add_option("configs", args->configs,
                  "Solver configs: YAML files or embedded names such as "
                  "solvers/gn_cholmod.yaml")
      ->required();
  sub->add_option("--out", args->out, "Output folder")->check(OutputFolder());
  sub->add_option("--pipeline-config", args->pipeline_config,
                  "Pipeline config for a SEQUENCE (default: the embedded "
                  "configs/default.yaml)");
  sub->add_option("--set", args->sets,
                  "Override a pipeline config key: key=value")
      ->take_all();
  AddSequenceOptions(sub, &args->sequence_options);
  AddFrameCountOption(sub, "--frames", &args->frames,
                      "Use the first N frames of a SEQUENCE (0 = all)");
  AddThreadsOption(sub, &args->threads,
                   "Threads for bundling and every solver (0 = each config's)");
  sub->add_flag("--no-reference", args->no_reference,
                "Skip the CHOLMOD reference solves (no gap column)");
  sub->add_flag("--dry-run", args->dry_run,
                "Validate the configs and the input kind, then stop");
  sub->add_flag("--quiet", args->quiet, "No progress or table");
  AddVerboseFlag(sub);
  sub->callback([args, exit_code] {
    if (args->out.empty() && !args->dry_run) {
      *exit_code =
          ReportStatus("compare", InvalidArgument("--out is required"));
      return;
    }
    *exit_code = ReportStatus("compare", RunCompare(*args));
  });
}

}  // namespace bundle
