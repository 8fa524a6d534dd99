// bundlekit eval: ATE / RPE of an estimated trajectory against ground truth
// exactly as TUM's evaluate_ate.py / evaluate_rpe.py define them, an SVG
// plot, and mesh accuracy / completeness.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "libbundle/eval/html_report.h"
#include "libbundle/eval/mesh_eval.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/eval/trajectory_plot.h"
#include "libbundle/io/ply.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

// Fewer matched poses than this get a warning: the alignment absorbs them.
constexpr size_t kMinMeaningfulPoses = 4;

struct EvalArgs {
  std::string gt;
  std::string est;
  std::string format = "auto";
  bool scale = false;
  double delta = 1.0;
  std::string delta_unit = "s";
  bool all_pairs = false;
  double max_difference = 0.02;
  double offset = 0.0;
  bool json = false;
  std::string plot;
  std::string mesh;
  std::string gt_mesh;
  std::string out;  // report.json + report.html when set
  double mesh_threshold = 0.05;
  double mesh_spacing = 0.01;
  bool mesh_as_is = false;  // no ATE alignment of the mesh
  // Set by CLI11 when the option was given.
  bool delta_given = false;
  bool delta_unit_given = false;
};

StatusOr<Trajectory> LoadTrajectory(const std::string& path,
                                    const std::string& format) {
  if (format == "tum") return ReadTumTrajectory(path);
  if (format == "log") return ReadRedwoodLog(path);
  return ReadTrajectory(path);
}

std::string Fixed(double value) {
  if (!(std::fabs(value) < 1e15)) return FormatDouble(value);  // no 300 digits
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6f", value);
  return buffer;
}

nlohmann::json StatsJson(const ErrorStats& s) {
  return {{"count", s.count},   {"rmse", s.rmse}, {"mean", s.mean},
          {"median", s.median}, {"std", s.std},   {"min", s.min},
          {"max", s.max}};
}

std::string StatsRow(const std::string& label, const ErrorStats& s) {
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer),
                "%-22s %10.6f %10.6f %10.6f %10.6f %10.6f %10.6f\n",
                label.c_str(), s.rmse, s.mean, s.median, s.std, s.min, s.max);
  return buffer;
}

std::string StatsHeader(const std::string& label) {
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), "%-22s %10s %10s %10s %10s %10s %10s\n",
                label.c_str(), "rmse", "mean", "median", "std", "min", "max");
  return buffer;
}

std::string DeltaName(const RpeOptions& options) {
  return FormatDouble(options.delta, 6) + " " + RpeUnitName(options.unit);
}

// Runs the evaluation; InvalidArgument for bad usage (exit code 2).
Status RunEval(const EvalArgs& args) {
  const bool trajectories = !args.gt.empty() || !args.est.empty();
  const bool meshes = !args.mesh.empty() || !args.gt_mesh.empty();
  if (!trajectories && !meshes) {
    return InvalidArgument(
        "nothing to evaluate; give --gt GT --est EST and/or --mesh EST.ply "
        "--gt-mesh GT.ply");
  }
  if (trajectories && (args.gt.empty() || args.est.empty())) {
    return InvalidArgument("--gt and --est go together");
  }
  if (meshes && (args.mesh.empty() || args.gt_mesh.empty())) {
    return InvalidArgument("--mesh and --gt-mesh go together");
  }
  if (!args.plot.empty() && !trajectories) {
    return InvalidArgument("--plot needs --gt and --est");
  }
  RpeUnit unit = RpeUnit::kSeconds;
  if (!ParseRpeUnit(args.delta_unit, &unit)) {
    return InvalidArgument("--delta-unit '" + args.delta_unit +
                           "'; expected f, s, m, rad or deg");
  }
  AteOptions ate_options;
  ate_options.max_difference = args.max_difference;
  ate_options.offset = args.offset;
  ate_options.estimate_scale = args.scale;
  std::string error;
  if (!ate_options.Validate(&error)) {
    return InvalidArgument(error);
  }
  // Fixed deltas: the one asked for, or both 1 s and 1 frame.
  std::vector<RpeOptions> rpe_options;
  const bool explicit_delta = args.delta_given || args.delta_unit_given;
  if (explicit_delta) {
    RpeOptions options;
    options.delta = args.delta;
    options.unit = unit;
    rpe_options.push_back(options);
  } else {
    RpeOptions seconds;
    RpeOptions frames;
    frames.unit = RpeUnit::kFrames;
    rpe_options = {seconds, frames};
  }
  for (RpeOptions& options : rpe_options) {
    options.offset = args.offset;
    options.all_pairs = args.all_pairs;
    if (!options.Validate(&error)) {
      return InvalidArgument(error);
    }
  }
  if (args.all_pairs) rpe_options.resize(1);
  MeshEvalOptions mesh_options;
  mesh_options.threshold = args.mesh_threshold;
  mesh_options.sample_spacing = args.mesh_spacing;
  if (!mesh_options.Validate(&error)) {
    return InvalidArgument(error);
  }

  nlohmann::json json;
  std::ostringstream text;
  HtmlReport report("bundlekit eval: " +
                    (trajectories ? args.est + " vs " + args.gt
                                  : args.mesh + " vs " + args.gt_mesh));
  // The alignment of the cameras' views (AteResult::gt_from_est_views),
  // applied to the mesh (unless --mesh-as-is).
  std::optional<Similarity> gt_from_est;
  if (trajectories) {
    StatusOr<Trajectory> gt = LoadTrajectory(args.gt, args.format);
    if (!gt.ok()) return gt.status();
    StatusOr<Trajectory> est = LoadTrajectory(args.est, args.format);
    if (!est.ok()) return est.status();
    StatusOr<AteResult> ate = ComputeAte(*gt, *est, ate_options);
    if (!ate.ok()) return ate.status();
    if (ate->matches.size() < kMinMeaningfulPoses) {
      // The alignment has 6 (7 with scale) degrees of freedom: it fits one
      // to three poses (almost) exactly, and ATE ~ 0 says nothing.
      std::cerr << "bundlekit eval: warning: only " << ate->matches.size()
                << " matched pose(s); the ATE of fewer than "
                << kMinMeaningfulPoses
                << " is mostly absorbed by the alignment and says little\n";
    }

    gt_from_est = ate->gt_from_est_views;
    const double scale = ate->gt_from_est.scale;
    text << "ground truth:  " << args.gt << " (" << gt->size() << " poses)\n"
         << "estimate:      " << args.est << " (" << ate->num_est
         << " valid poses, " << ate->num_est_invalid << " invalid)\n"
         << "matched:       " << ate->matches.size() << " poses within "
         << FormatDouble(args.max_difference) << " s\n"
         << "alignment:     "
         << (args.scale
                 ? "similarity (Umeyama), scale " + FormatDouble(scale, 9)
                 : std::string("rigid (Horn), no scale"))
         << "\n\n"
         << StatsHeader("ATE")
         << StatsRow("  translation [m]", ate->translation);
    json["ground_truth"] = {{"path", args.gt}, {"poses", gt->size()}};
    json["estimate"] = {{"path", args.est},
                        {"valid_poses", ate->num_est},
                        {"invalid_poses", ate->num_est_invalid}};
    json["ate"] = StatsJson(ate->translation);
    json["ate"]["matched"] = ate->matches.size();
    json["ate"]["max_difference"] = args.max_difference;
    json["ate"]["scale"] = scale;
    json["ate"]["scale_estimated"] = args.scale;

    text << "\n" << StatsHeader("RPE");
    json["rpe"] = nlohmann::json::array();
    std::optional<RpeResult> first_rpe;
    for (RpeOptions options : rpe_options) {
      if (args.scale) options.scale = scale;
      StatusOr<RpeResult> rpe = ComputeRpe(*gt, *est, options);
      const std::string name =
          options.all_pairs ? std::string("all pairs") : DeltaName(options);
      nlohmann::json entry = {{"delta", options.delta},
                              {"unit", RpeUnitName(options.unit)},
                              {"all_pairs", options.all_pairs}};
      if (!rpe.ok()) {
        // A default delta the data is too short for is reported, not fatal;
        // one the user asked for is.
        if (explicit_delta || options.all_pairs) {
          return rpe.status();
        }
        text << "  " << name << ": not available: " << rpe.status().message()
             << "\n";
        entry["error"] = rpe.status().message();
        json["rpe"].push_back(entry);
        continue;
      }
      text << StatsRow("  " + name + " trans [m]", rpe->translation)
           << StatsRow("  " + name + " rot [deg]", rpe->rotation);
      if (!first_rpe) first_rpe = *rpe;
      entry["pairs"] = rpe->pairs.size();
      entry["translation"] = StatsJson(rpe->translation);
      entry["rotation_deg"] = StatsJson(rpe->rotation);
      json["rpe"].push_back(entry);
    }
    report.AddSection("Trajectory");
    report.AddParagraph(
        std::to_string(ate->matches.size()) + " matched poses; RPE over " +
        (first_rpe ? std::to_string(first_rpe->pairs.size()) + " pairs"
                   : std::string("no pairs (too short)")) +
        (args.scale ? "; similarity alignment" : "; rigid alignment"));
    AddTrajectoryFigures(*gt, *est, *ate, first_rpe ? &*first_rpe : nullptr,
                         &report);
    if (!args.plot.empty()) {
      TrajectoryPlotOptions plot_options;
      plot_options.title = "ATE RMSE " +
                           FormatDouble(ate->translation.rmse, 4) +
                           " m: " + args.est + " vs " + args.gt;
      const Status written =
          WriteTrajectoryPlotSvg(args.plot, *gt, *est, *ate, plot_options);
      if (!written.ok()) return written;
      text << "\nplot:          " << args.plot << "\n";
      json["plot"] = args.plot;
    }
  }
  if (meshes) {
    StatusOr<TriangleMesh> estimate = ReadPly(args.mesh);
    if (!estimate.ok()) return estimate.status();
    StatusOr<TriangleMesh> ground_truth = ReadPly(args.gt_mesh);
    if (!ground_truth.ok()) return ground_truth.status();
    const bool align = gt_from_est && !args.mesh_as_is;
    StatusOr<MeshEvalResult> result =
        EvaluateMesh(align ? AlignMesh(*estimate, *gt_from_est) : *estimate,
                     *ground_truth, mesh_options);
    if (!result.ok()) {
      return DataError(args.mesh + " vs " + args.gt_mesh + ": " +
                       result.status().message());
    }
    if (trajectories) text << "\n";
    text << "mesh:          " << args.mesh << " (" << estimate->vertices.size()
         << " vertices)\n"
         << "gt mesh:       " << args.gt_mesh << " ("
         << ground_truth->faces.size() << " faces, " << result->num_gt_samples
         << " surface samples)\n"
         << "mesh frame:    "
         << (align ? "mapped by the alignment of the trajectory's views"
                   : "as is (no alignment)")
         << "\n\n"
         << StatsHeader("mesh [m]") << StatsRow("  accuracy", result->accuracy)
         << StatsRow("  completeness dist", result->completeness_distance)
         << "  within " << FormatDouble(result->threshold) << " m: precision "
         << Fixed(result->precision) << ", completeness "
         << Fixed(result->completeness) << ", F-score "
         << Fixed(result->f_score) << "\n";
    report.AddSection("Mesh");
    report.AddKeyValues(
        {{"mesh", args.mesh},
         {"ground-truth mesh", args.gt_mesh},
         {"accuracy mean / median / max [m]",
          FormatDouble(result->accuracy.mean, 4) + " / " +
              FormatDouble(result->accuracy.median, 4) + " / " +
              FormatDouble(result->accuracy.max, 4)},
         {"completeness within " + FormatDouble(result->threshold) + " m",
          Fixed(result->completeness)},
         {"precision", Fixed(result->precision)},
         {"F-score", Fixed(result->f_score)}});
    json["mesh"] = {
        {"path", args.mesh},
        {"gt_path", args.gt_mesh},
        {"aligned_by_views", align},
        {"threshold", result->threshold},
        {"accuracy", StatsJson(result->accuracy)},
        {"completeness_distance", StatsJson(result->completeness_distance)},
        {"precision", result->precision},
        {"completeness", result->completeness},
        {"f_score", result->f_score},
        {"gt_samples", result->num_gt_samples}};
  }
  if (!args.out.empty()) {
    Status written = CreateDirectories(args.out);
    if (written.ok()) {
      written = WriteFileAtomically(JoinPath(args.out, "report.json"),
                                    json.dump(2) + "\n");
    }
    if (written.ok()) written = report.Write(JoinPath(args.out, "report.html"));
    if (!written.ok()) return written;
    text << "\nreport:        " << JoinPath(args.out, "report.html") << "\n";
  }
  if (args.json) {
    std::cout << json.dump(2) << "\n";
  } else {
    std::cout << text.str();
  }
  return Status::Ok();
}

}  // namespace

void AddEvalCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand(
      "eval",
      "ATE/RPE of a trajectory against ground truth (TUM benchmark "
      "definitions), and mesh accuracy/completeness");
  auto args = std::make_shared<EvalArgs>();
  sub->add_option("--gt", args->gt,
                  "Ground-truth trajectory (TUM 'ts tx ty tz qx qy qz qw', or "
                  ".log)")
      ->check(ReadableFile());
  sub->add_option("--est", args->est, "Estimated trajectory (same formats)")
      ->check(ReadableFile());
  sub->add_option("--format", args->format,
                  "Trajectory format: tum, log, or auto (by extension)")
      ->check(CLI::IsMember({"auto", "tum", "log"}))
      ->capture_default_str();
  sub->add_flag("--scale", args->scale,
                "Align with a similarity (Umeyama) instead of rigid (Horn); "
                "the scale also applies to RPE");
  CLI::Option* delta =
      sub->add_option("--delta", args->delta,
                      "RPE delta (default: report both 1 s and 1 frame)");
  CLI::Option* delta_unit =
      sub->add_option("--delta-unit", args->delta_unit,
                      "Unit of --delta: f, s, m, rad or deg (default s)");
  sub->add_flag("--all-pairs", args->all_pairs,
                "RPE over every pair of frames instead of a fixed delta");
  sub->add_option("--max-difference", args->max_difference,
                  "Largest timestamp difference for an ATE match, seconds")
      ->capture_default_str();
  sub->add_option("--offset", args->offset,
                  "Time offset added to the estimate's timestamps, seconds")
      ->capture_default_str();
  sub->add_flag("--json", args->json, "Print JSON instead of a table");
  sub->add_option("--plot", args->plot,
                  "Write an SVG plot (top view and ATE per frame)");
  sub->add_option("--out", args->out,
                  "Also write report.json and report.html (plots) here")
      ->check(OutputFolder());
  sub->add_option("--mesh", args->mesh, "Estimated mesh (PLY)")
      ->check(ReadableFile());
  sub->add_option("--gt-mesh", args->gt_mesh, "Ground-truth mesh (PLY)")
      ->check(ReadableFile());
  sub->add_flag(
      "--mesh-as-is", args->mesh_as_is,
      "With --gt/--est: evaluate the mesh in its own frame instead "
      "of mapping it by the alignment of the trajectory's views (centres "
      "and points 1 m along each camera's axes)");
  sub->add_option("--mesh-threshold", args->mesh_threshold,
                  "Distance for precision/completeness, metres")
      ->capture_default_str();
  sub->add_option("--mesh-spacing", args->mesh_spacing,
                  "Ground-truth surface sample spacing, metres")
      ->capture_default_str();
  sub->callback([args, delta, delta_unit, exit_code] {
    args->delta_given = delta->count() > 0;
    args->delta_unit_given = delta_unit->count() > 0;
    *exit_code = ReportStatus("eval", RunEval(*args));
  });
}

}  // namespace bundle
