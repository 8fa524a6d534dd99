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
// solver_config.h; exit 2 naming the file, key and allowed values). A
// reference solve runs for every distinct robust loss among the configs
// (libbundle/bundling/problem/bundle_reference.h: Levenberg-Marquardt + CHOLMOD
// to convergence, then with the dense association frozen until it is at a fixed
// point or no longer matters), so each row has the gap of its final cost to an
// optimum of the same energy. A row whose |gap| exceeds its config's
// compare.cost_tolerance is flagged, with the reason (how the solver stopped,
// PCG steps cut at their iteration limit, a reference that did not converge).
// Outputs (atomic):
//   compare.json / compare.csv / compare.md   the table (also printed)
//   cost_vs_iteration.svg, cost_vs_time.svg    one curve per config
//   poses/<config>.txt                        TUM, keyframe timestamps
//                                             (PROBLEM: the pose index)
//   problem.bin                               the problem at its start
//   report.html                               all of it on one page
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/pipeline_config.h"
#include "apps/sequence_options.h"
#include "apps/solver_config.h"
#include "apps/third_party_log.h"
#include "apps/tracking_config.h"
#include "libbundle/bundling/bundler.h"
#include "libbundle/bundling/problem/bundle_problem.h"
#include "libbundle/bundling/problem/bundle_reference.h"
#include "libbundle/eval/html_report.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/io/bundle_problem_io.h"
#include "libbundle/io/config.h"
#include "libbundle/io/sequence.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"
#include "solvers/solver.h"

namespace bundle {
namespace {

using Json = nlohmann::ordered_json;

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

// The problem every config starts from, with what is known about its poses.
struct ComparisonProblem {
  std::string source;
  BundleProblem problem;
  std::vector<Pose3d> initial;  // start of every solve
  std::vector<double> timestamps;
  // Ground truth per pose (valid = false where the sequence has none).
  Trajectory ground_truth;
  bool has_ground_truth = false;
  double bundling_s = 0.0;
};

struct TrajectoryErrors {
  bool ate_ok = false;
  AteResult ate;
  bool rpe_ok = false;
  RpeResult rpe;
};

struct Row {
  const SolverConfig* config = nullptr;
  SolverSummary summary;
  std::vector<Pose3d> poses;
  double reference_cost = -1.0;  // < 0: no reference
  const ReferenceSummary* reference = nullptr;
  TrajectoryErrors errors;
};

bool IsProblemFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  return in.read(magic, 8) && std::string(magic, 8) == "BNDLPROB";
}

std::string LinearSolverName(const SolverOptions& o) {
  switch (o.type) {
    case SolverType::kGaussNewton:
    case SolverType::kLevenbergMarquardt:
      return LinearSolverTypeName(o.linear);
    case SolverType::kLbfgs:
    case SolverType::kGradientDescent:
    case SolverType::kBfgs:
      return "-";
    case SolverType::kNewton:
      return "dense";
    case SolverType::kCeres:
      return CeresLinearSolverName(o.ceres_linear_solver);
  }
  return "-";
}

std::string LossName(const SolverOptions& o) {
  if (!o.override_loss) return "problem";
  return std::string(LossTypeName(o.loss.type)) +
         (o.loss.type == LossType::kL2
              ? ""
              : "(" + FormatDouble(o.loss.scale, 4) + ")");
}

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

StatusOr<ComparisonProblem> BuildFromSequence(const CompareArgs& args,
                                              const PipelineOptions& options) {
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
  Timer timer;
  StatusOr<BundlingResult> result = RunBundling(*reader, options.bundling, run);
  if (!result.ok()) return result.status();
  ComparisonProblem out;
  out.source = args.input;
  out.bundling_s = timer.ElapsedSeconds();
  out.problem = std::move(result->global_problem);
  out.initial = result->global_initial_poses;
  if (out.problem.NumPoses() < 2) {
    return DataError(args.input + ": the global keyframe problem has " +
                     std::to_string(out.problem.NumPoses()) +
                     " pose(s); nothing to compare (use more frames)");
  }
  for (size_t q = 0; q < result->global_problem_frames.size(); ++q) {
    const FrameInfo& info = reader->Frame(result->global_problem_frames[q]);
    out.timestamps.push_back(info.timestamp);
    StampedPose gt;
    gt.timestamp = info.timestamp;
    gt.valid = info.world_from_cam_gt.has_value();
    if (gt.valid) {
      gt.world_from_cam = *info.world_from_cam_gt;
      out.has_ground_truth = true;
    }
    out.ground_truth.push_back(gt);
  }
  return out;
}

StatusOr<ComparisonProblem> BuildFromFile(const std::string& path) {
  StatusOr<BundleProblem> problem = ReadBundleProblem(path);
  if (!problem.ok()) return problem.status();
  ComparisonProblem out;
  out.source = path;
  out.problem = std::move(*problem);
  out.initial = out.problem.Poses();
  for (int i = 0; i < out.problem.NumPoses(); ++i) {
    out.timestamps.push_back(i);
  }
  return out;
}

Trajectory Stamped(const ComparisonProblem& p,
                   const std::vector<Pose3d>& poses) {
  Trajectory t;
  for (size_t i = 0; i < poses.size(); ++i) {
    t.push_back({p.timestamps[i], poses[i], true});
  }
  return t;
}

Trajectory ValidGroundTruth(const ComparisonProblem& p) {
  Trajectory gt;
  for (const StampedPose& g : p.ground_truth) {
    if (g.valid) gt.push_back(g);
  }
  return gt;
}

TrajectoryErrors Evaluate(const ComparisonProblem& p,
                          const std::vector<Pose3d>& poses) {
  TrajectoryErrors e;
  if (!p.has_ground_truth) return e;
  const Trajectory gt = ValidGroundTruth(p);
  const Trajectory est = Stamped(p, poses);
  StatusOr<AteResult> ate = ComputeAte(gt, est);
  if (ate.ok()) {
    e.ate_ok = true;
    e.ate = std::move(*ate);
  }
  RpeOptions rpe_options;
  rpe_options.unit = RpeUnit::kFrames;  // consecutive keyframes
  StatusOr<RpeResult> rpe = ComputeRpe(gt, est, rpe_options);
  if (rpe.ok()) {
    e.rpe_ok = true;
    e.rpe = std::move(*rpe);
  }
  return e;
}

// Solves from the common start; leaves the problem's poses at the result.
SolverSummary SolveFromStart(const SolverOptions& options,
                             ComparisonProblem* p) {
  for (int i = 0; i < p->problem.NumPoses(); ++i) {
    p->problem.SetPose(i, p->initial[i]);
  }
  NllsProblem nlls = p->problem.BuildNllsProblem();
  return Solve(options, &nlls);
}

// The reference of a config's loss
// (libbundle/bundling/problem/bundle_reference.h) from the common start; leaves
// the problem's poses at the reference point.
ReferenceSummary SolveReferenceFromStart(const SolverOptions& config,
                                         ComparisonProblem* p) {
  for (int i = 0; i < p->problem.NumPoses(); ++i) {
    p->problem.SetPose(i, p->initial[i]);
  }
  BundleReferenceOptions options;
  options.solver = ReferenceSolverOptions(config);
  return SolveReference(options, &p->problem);
}

std::string Cell(double value, int digits) {
  return FormatDouble(value, digits);
}

// Table columns, shared by the terminal, Markdown and CSV forms.
std::vector<std::string> Header(bool gt, bool reference) {
  std::vector<std::string> h = {"config",     "solver",       "linear",
                                "loss",       "termination",  "iterations",
                                "linear_its", "initial_cost", "final_cost"};
  if (reference) {
    h.push_back("reference_cost");
    h.push_back("relative_gap");
    h.push_back("tolerance");
  }
  h.push_back("time_s");
  if (gt) {
    h.push_back("ate_rmse_m");
    h.push_back("rpe_trans_rmse_m");
    h.push_back("rpe_rot_rmse_deg");
  }
  if (reference) h.push_back("flag");
  return h;
}

double RelativeGap(const Row& r) {
  return (r.summary.final_cost - r.reference_cost) /
         std::max(r.reference_cost, 1e-300);
}

bool WithinTolerance(const Row& r) {
  return std::abs(RelativeGap(r)) <= r.config->cost_tolerance;
}

// Why a row's |gap| exceeds its tolerance (empty when it does not).
std::string FlagReason(const Row& r) {
  if (r.reference == nullptr || WithinTolerance(r)) return "";
  const double gap = RelativeGap(r);
  const std::string tolerance = FormatDouble(r.config->cost_tolerance, 3);
  std::string reason;
  if (gap < 0.0) {
    reason = "below the reference by " + FormatDouble(-gap, 3) + " > " +
             tolerance + ": ";
    if (!r.reference->converged) {
      reason += "the reference is not converged";
    } else if (!r.reference->fixed_point &&
               -gap <= r.reference->association_resolution) {
      reason += "within the resolution " +
                FormatDouble(r.reference->association_resolution, 3) +
                " of the piecewise dense energy (another set of switched "
                "rows)";
    } else {
      reason += "another local minimum of the piecewise dense energy";
    }
    return reason;
  }
  reason = "gap " + FormatDouble(gap, 3) + " > " + tolerance + ": ";
  const double live = r.reference->live.final_cost;
  if (r.reference->cost < live && std::abs(r.summary.final_cost - live) <=
                                      r.config->cost_tolerance * live) {
    return reason +
           "at the reference's live-association optimum (its first stage); "
           "the reference's frozen rounds found a lower piece of the "
           "piecewise dense energy that a solver of the live energy does not "
           "reach";
  }
  if (!r.reference->fixed_point && gap <= r.reference->association_resolution) {
    reason += "within the resolution " +
              FormatDouble(r.reference->association_resolution, 3) +
              " of the piecewise dense energy (" +
              std::to_string(r.reference->last_frozen_changes) +
              " rows switch association at the frozen optimum), so the "
              "tolerance is finer than the live energy resolves; ";
  }
  switch (r.summary.termination) {
    case TerminationType::kFailure:
      reason += "failed (" + r.summary.message + ")";
      break;
    case TerminationType::kNoConvergence:
      reason += "iteration limit (" + r.summary.message + ")";
      break;
    case TerminationType::kConvergence:
      reason += "stopped by its own test short of the optimum (" +
                r.summary.message + ")";
      break;
  }
  const SolverOptions& o = r.config->solver;
  const bool pcg = (o.type == SolverType::kGaussNewton ||
                    o.type == SolverType::kLevenbergMarquardt) &&
                   o.linear == LinearSolverType::kPcg;
  if (pcg) {
    int capped = 0;
    int steps = 0;
    for (const IterationSummary& it : r.summary.per_iteration) {
      if (it.iteration == 0) continue;
      ++steps;
      if (it.linear_iterations >= o.pcg_max_iterations) ++capped;
    }
    if (capped > 0) {
      reason += "; PCG stopped at solver.pcg_max_iterations = " +
                std::to_string(o.pcg_max_iterations) + " in " +
                std::to_string(capped) + " of " + std::to_string(steps) +
                " steps (inexact steps)";
    }
  }
  if (!r.reference->converged) reason += "; the reference is not converged";
  return reason;
}

std::vector<std::string> Cells(const Row& r, bool gt, bool reference) {
  std::vector<std::string> c = {
      r.config->name,
      SolverTypeName(r.config->solver.type),
      LinearSolverName(r.config->solver),
      LossName(r.config->solver),
      TerminationTypeName(r.summary.termination),
      std::to_string(r.summary.iterations),
      std::to_string(r.summary.total_linear_iterations),
      Cell(r.summary.initial_cost, 9),
      Cell(r.summary.final_cost, 9)};
  if (reference) {
    c.push_back(Cell(r.reference_cost, 9));
    c.push_back(Cell(RelativeGap(r), 3));
    c.push_back(Cell(r.config->cost_tolerance, 3));
  }
  c.push_back(Cell(r.summary.total_time_s, 4));
  if (gt) {
    c.push_back(r.errors.ate_ok ? Cell(r.errors.ate.translation.rmse, 4) : "-");
    c.push_back(r.errors.rpe_ok ? Cell(r.errors.rpe.translation.rmse, 4) : "-");
    c.push_back(r.errors.rpe_ok ? Cell(r.errors.rpe.rotation.rmse, 4) : "-");
  }
  if (reference) {
    const std::string reason = FlagReason(r);
    c.push_back(reason.empty() ? "ok" : "FLAG: " + reason);
  }
  return c;
}

std::string TerminalTable(const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width(header.size());
  for (size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      width[c] = std::max(width[c], row[c].size());
    }
  }
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& cells) {
    for (size_t c = 0; c < cells.size(); ++c) {
      out << (c ? "  " : "") << cells[c]
          << std::string(width[c] - cells[c].size(), ' ');
    }
    out << "\n";
  };
  line(header);
  for (const auto& row : rows) line(row);
  return out.str();
}

std::string MarkdownTable(const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows) {
  std::string out = "|";
  for (const std::string& h : header) out += " " + h + " |";
  out += "\n|";
  for (size_t c = 0; c < header.size(); ++c) out += c < 2 ? "---|" : "---:|";
  out += "\n";
  for (const auto& row : rows) {
    out += "|";
    for (const std::string& cell : row) {
      std::string escaped;
      for (char c : cell)
        escaped += c == '|' ? std::string("\\|") : std::string(1, c);
      out += " " + escaped + " |";
    }
    out += "\n";
  }
  return out;
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text)
    quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string CsvTable(const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  for (size_t c = 0; c < header.size(); ++c) {
    out += (c ? "," : "") + CsvField(header[c]);
  }
  out += "\n";
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      out += (c ? "," : "") + CsvField(row[c]);
    }
    out += "\n";
  }
  return out;
}

Json ErrorsJson(const TrajectoryErrors& e) {
  Json j = Json::object();
  if (e.ate_ok) {
    j["ate_rmse_m"] = e.ate.translation.rmse;
    j["ate_max_m"] = e.ate.translation.max;
    j["ate_matched"] = e.ate.matches.size();
  }
  if (e.rpe_ok) {
    j["rpe_translation_rmse_m"] = e.rpe.translation.rmse;
    j["rpe_rotation_rmse_deg"] = e.rpe.rotation.rmse;
    j["rpe_pairs"] = e.rpe.pairs.size();
  }
  return j;
}

Status RunCompare(const CompareArgs& args) {
  // --- everything that can be checked, before any work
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
  const bool from_file = IsProblemFile(args.input);
  PipelineOptions pipeline;
  if (!from_file) {
    BUNDLE_RETURN_IF_ERROR(LoadPipeline(args, &pipeline));
  } else if (!args.sets.empty() || !args.pipeline_config.empty()) {
    return InvalidArgument("--pipeline-config and --set apply to a SEQUENCE; " +
                           args.input + " is a problem file");
  }
  if (args.dry_run) {
    std::cout << "input: " << args.input
              << (from_file ? " (problem file)" : " (sequence)") << "\n";
    for (const SolverConfig& c : configs) {
      std::cout << "config " << c.name << ": " << c.solver.Name() << ", loss "
                << LossName(c.solver) << ", cost_tolerance "
                << FormatDouble(c.cost_tolerance, 3) << " (" << c.source
                << ")\n";
    }
    return Status::Ok();
  }

  // --- the problem, once
  StatusOr<ComparisonProblem> built =
      from_file ? BuildFromFile(args.input) : BuildFromSequence(args, pipeline);
  if (!built.ok()) return built.status();
  ComparisonProblem& p = *built;
  BUNDLE_RETURN_IF_ERROR(p.problem.Validate());
  BUNDLE_RETURN_IF_ERROR(CreateDirectories(JoinPath(args.out, "poses")));
  for (int i = 0; i < p.problem.NumPoses(); ++i) {
    p.problem.SetPose(i, p.initial[i]);
  }
  BUNDLE_RETURN_IF_ERROR(
      WriteBundleProblem(JoinPath(args.out, "problem.bin"), p.problem));
  const TrajectoryErrors initial_errors = Evaluate(p, p.initial);

  // --- references (one per distinct loss), then every config
  const bool with_reference = !args.no_reference;
  // std::map: stable addresses for the rows' pointers.
  std::map<std::tuple<bool, int, double>, ReferenceSummary> references;
  std::vector<std::pair<std::string, const ReferenceSummary*>> reference_list;
  std::vector<Row> rows;
  for (const SolverConfig& config : configs) {
    Row row;
    row.config = &config;
    if (with_reference) {
      const SolverOptions& o = config.solver;
      const auto key = std::make_tuple(
          o.override_loss, o.override_loss ? static_cast<int>(o.loss.type) : -1,
          o.override_loss ? o.loss.scale : 0.0);
      auto it = references.find(key);
      if (it == references.end()) {
        it = references.emplace(key, SolveReferenceFromStart(o, &p)).first;
        reference_list.emplace_back(LossName(o), &it->second);
        if (!args.quiet) {
          std::cerr << "bundlekit compare: reference (loss " << LossName(o)
                    << "): " << it->second.message << "\n";
        }
      }
      row.reference_cost = it->second.cost;
      row.reference = &it->second;
    }
    row.summary = SolveFromStart(config.solver, &p);
    row.poses = p.problem.Poses();
    row.errors = Evaluate(p, row.poses);
    if (!args.quiet) {
      std::cerr << "bundlekit compare: " << config.name << ": "
                << row.summary.BriefReport() << "\n";
    }
    rows.push_back(std::move(row));
  }

  // --- table
  const bool gt = p.has_ground_truth;
  const std::vector<std::string> header = Header(gt, with_reference);
  std::vector<std::vector<std::string>> cells;
  for (const Row& r : rows) cells.push_back(Cells(r, gt, with_reference));
  const std::string terminal = TerminalTable(header, cells);
  if (!args.quiet) {
    std::cout << terminal;
    int flagged = 0;
    for (const Row& r : rows) flagged += FlagReason(r).empty() ? 0 : 1;
    if (with_reference) {
      std::cout << flagged << " of " << rows.size()
                << " config(s) flagged: |relative_gap| above "
                   "compare.cost_tolerance\n";
    }
  }
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(args.out, "compare.md"),
                                             MarkdownTable(header, cells)));
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(args.out, "compare.csv"),
                                             CsvTable(header, cells)));

  Json json;
  json["input"] = args.input;
  json["input_kind"] = from_file ? "problem" : "sequence";
  json["problem"] = {{"poses", p.problem.NumPoses()},
                     {"sparse_correspondences", p.problem.sparse().size()},
                     {"dense_pairs", p.problem.dense_pairs().size()},
                     {"has_ground_truth", gt}};
  if (!from_file) json["bundling_s"] = p.bundling_s;
  json["initial"] = ErrorsJson(initial_errors);
  if (with_reference) {
    Json refs = Json::array();
    for (const auto& [loss, ref] : reference_list) {
      Json j;
      j["loss"] = loss;
      j["converged"] = ref->converged;
      j["cost"] = ref->cost;
      j["gradient_max_norm"] = ref->gradient_max_norm;
      j["smooth_gradient_max_norm"] = ref->smooth_gradient_max_norm;
      j["fixed_point"] = ref->fixed_point;
      j["frozen_optimum_cost"] = ref->frozen_optimum_cost;
      j["association_resolution"] = ref->association_resolution;
      j["rows_switching_at_frozen_optimum"] = ref->last_frozen_changes;
      // The live solve alone (the reference before the frozen rounds).
      j["live_cost"] = ref->live.final_cost;
      j["live_iterations"] = ref->live.iterations;
      j["live_termination"] = TerminationTypeName(ref->live.termination);
      j["frozen_rounds"] = ref->frozen.size();
      j["association_changes"] = ref->association_changes;
      j["dense_rows"] = ref->num_dense_rows;
      j["time_s"] = ref->total_time_s;
      j["message"] = ref->message;
      refs.push_back(j);
    }
    json["references"] = refs;
  }
  Json results = Json::array();
  for (const Row& r : rows) {
    Json j;
    j["config"] = r.config->name;
    j["source"] = r.config->source;
    j["solver"] = SolverTypeName(r.config->solver.type);
    j["linear_solver"] = LinearSolverName(r.config->solver);
    j["loss"] = LossName(r.config->solver);
    j["cost_tolerance"] = r.config->cost_tolerance;
    if (with_reference) {
      j["reference_cost"] = r.reference_cost;
      j["relative_gap"] = RelativeGap(r);
      j["within_tolerance"] = WithinTolerance(r);
      j["reference_converged"] = r.reference->converged;
      j["flag"] = FlagReason(r);
    }
    j["summary"] = SolverSummaryJson(r.summary, true);
    j["evaluation"] = ErrorsJson(r.errors);
    results.push_back(j);
  }
  json["results"] = results;
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(args.out, "compare.json"),
                                             json.dump(2) + "\n"));

  // --- poses and plots
  for (const Row& r : rows) {
    BUNDLE_RETURN_IF_ERROR(WriteTumTrajectory(
        JoinPath(JoinPath(args.out, "poses"), r.config->name + ".txt"),
        Stamped(p, r.poses)));
  }
  std::vector<std::string> chart_svgs;
  for (const bool by_time : {false, true}) {
    std::vector<ChartSeries> series;
    for (size_t k = 0; k < rows.size(); ++k) {
      series.push_back(
          ConvergenceSeries(rows[k].config->name, rows[k].summary, by_time));
    }
    LineChartOptions options;
    options.width = 900;
    options.height = 420;
    options.title = by_time ? "Cost vs time" : "Cost vs iteration";
    options.x_label = by_time ? "time [s]" : "iteration";
    options.y_label = "cost";
    options.log_y = true;
    chart_svgs.push_back(RenderLineChartSvg(series, options));
    BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(
        JoinPath(args.out,
                 by_time ? "cost_vs_time.svg" : "cost_vs_iteration.svg"),
        chart_svgs.back()));
  }

  // --- report.html
  HtmlReport report("bundlekit compare: " + args.input);
  report.AddSection("Problem");
  std::vector<std::pair<std::string, std::string>> facts = {
      {"input", args.input + (from_file ? " (problem file)" : " (sequence)")},
      {"poses", std::to_string(p.problem.NumPoses())},
      {"sparse correspondences", std::to_string(p.problem.sparse().size())},
      {"dense pairs", std::to_string(p.problem.dense_pairs().size())}};
  if (!from_file) {
    facts.push_back({"bundling time [s]", FormatDouble(p.bundling_s, 4)});
  }
  if (initial_errors.ate_ok) {
    facts.push_back({"initial keyframe ATE RMSE [m]",
                     FormatDouble(initial_errors.ate.translation.rmse, 4)});
  }
  for (const auto& [loss, ref] : reference_list) {
    facts.push_back({"reference (loss " + loss + ")", ref->message});
  }
  report.AddKeyValues(facts);
  report.AddSection("Results");
  report.AddTable(header, cells);
  report.AddSection("Convergence");
  report.AddSvg(chart_svgs[0], "cost after each accepted iteration");
  report.AddSvg(chart_svgs[1], "cost against cumulative wall time");
  std::vector<std::string> labels;
  std::vector<double> times;
  for (const Row& r : rows) {
    labels.push_back(r.config->name);
    times.push_back(r.summary.total_time_s);
  }
  report.AddBarChart("Solve time per config", labels, times, "seconds");
  if (gt) {
    std::vector<double> ates;
    for (const Row& r : rows) {
      ates.push_back(r.errors.ate_ok ? r.errors.ate.translation.rmse : 0.0);
    }
    report.AddBarChart("Keyframe ATE RMSE per config", labels, ates, "metres");
    // The trajectory of the config with the lowest final cost.
    const Row* best = &rows[0];
    for (const Row& r : rows) {
      if (r.summary.final_cost < best->summary.final_cost) best = &r;
    }
    if (best->errors.ate_ok) {
      report.AddSection("Keyframe trajectory: " + best->config->name +
                        " (lowest final cost)");
      AddTrajectoryFigures(
          ValidGroundTruth(p), Stamped(p, best->poses), best->errors.ate,
          best->errors.rpe_ok ? &best->errors.rpe : nullptr, &report);
    }
  }
  return report.Write(JoinPath(args.out, "report.html"));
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
