// bundlekit eval: ATE / RPE of an estimated trajectory against ground truth
// exactly as TUM's evaluate_ate.py / evaluate_rpe.py define them, an SVG
// plot, and mesh accuracy / completeness
// (libbundle/controllers/evaluation_controller.h).
#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.h"
#include "libbundle/controllers/evaluation_controller.h"
#include "libbundle/util/file_util.h"

namespace bundle {
namespace {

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

// The evaluation the flags ask for; InvalidArgument for a bad --delta-unit
// (the rest is checked by EvaluationOptions::Validate).
StatusOr<EvaluationOptions> EvaluationOptionsOf(const EvalArgs& args) {
  RpeUnit unit = RpeUnit::kSeconds;
  if (!ParseRpeUnit(args.delta_unit, &unit)) {
    return InvalidArgument("--delta-unit '" + args.delta_unit +
                           "'; expected f, s, m, rad or deg");
  }
  EvaluationOptions options;
  options.gt = args.gt;
  options.est = args.est;
  options.format = args.format;
  options.ate.max_difference = args.max_difference;
  options.ate.offset = args.offset;
  options.ate.estimate_scale = args.scale;
  // Fixed deltas: the one asked for, or both 1 s and 1 frame.
  options.explicit_delta = args.delta_given || args.delta_unit_given;
  if (options.explicit_delta) {
    RpeOptions rpe;
    rpe.delta = args.delta;
    rpe.unit = unit;
    options.rpe.push_back(rpe);
  } else {
    RpeOptions frames;
    frames.unit = RpeUnit::kFrames;
    options.rpe = {RpeOptions(), frames};
  }
  for (RpeOptions& rpe : options.rpe) {
    rpe.offset = args.offset;
    rpe.all_pairs = args.all_pairs;
  }
  if (args.all_pairs) options.rpe.resize(1);
  options.plot = args.plot;
  options.mesh = args.mesh;
  options.gt_mesh = args.gt_mesh;
  options.mesh_eval.threshold = args.mesh_threshold;
  options.mesh_eval.sample_spacing = args.mesh_spacing;
  options.mesh_as_is = args.mesh_as_is;
  return options;
}

class EvalMessages : public EvaluationObserver {
 public:
  void OnWarning(const std::string& warning) override {
    std::cerr << "bundlekit eval: warning: " << warning << "\n";
  }
};

// Runs the evaluation; InvalidArgument for bad usage (exit code 2).
Status RunEval(const EvalArgs& args) {
  StatusOr<EvaluationOptions> options = EvaluationOptionsOf(args);
  if (!options.ok()) return options.status();
  EvalMessages messages;
  StatusOr<EvaluationResult> result =
      EvaluationController(*options).Run(&messages);
  if (!result.ok()) return result.status();
  if (!args.plot.empty()) {
    BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(args.plot, result->plot_svg));
  }
  std::string text = result->text;
  if (!args.out.empty()) {
    BUNDLE_RETURN_IF_ERROR(CreateDirectories(args.out));
    BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(
        JoinPath(args.out, "report.json"), result->json.dump(2) + "\n"));
    BUNDLE_RETURN_IF_ERROR(
        result->report.Write(JoinPath(args.out, "report.html")));
    text += "\nreport:        " + JoinPath(args.out, "report.html") + "\n";
  }
  std::cout << (args.json ? result->json.dump(2) + "\n" : text);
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
