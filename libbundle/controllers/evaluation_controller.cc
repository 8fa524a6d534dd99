#include "libbundle/controllers/evaluation_controller.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "libbundle/eval/trajectory_plot.h"
#include "libbundle/io/ply.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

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

}  // namespace

bool EvaluationOptions::Validate(std::string* error) const {
  const auto fail = [error](const std::string& message) {
    *error = message;
    return false;
  };
  if (!trajectories() && !meshes()) {
    return fail(
        "nothing to evaluate; give --gt GT --est EST and/or --mesh EST.ply "
        "--gt-mesh GT.ply");
  }
  if (trajectories() && (gt.empty() || est.empty())) {
    return fail("--gt and --est go together");
  }
  if (meshes() && (mesh.empty() || gt_mesh.empty())) {
    return fail("--mesh and --gt-mesh go together");
  }
  if (!plot.empty() && !trajectories()) {
    return fail("--plot needs --gt and --est");
  }
  if (!ate.Validate(error)) return false;
  for (const RpeOptions& options : rpe) {
    if (!options.Validate(error)) return false;
  }
  return mesh_eval.Validate(error);
}

Status EvaluationController::EvaluateTrajectories(
    EvaluationObserver* observer, EvaluationResult* result,
    std::optional<Similarity>* gt_from_est) const {
  std::ostringstream text;
  StatusOr<Trajectory> gt = LoadTrajectory(options_.gt, options_.format);
  if (!gt.ok()) return gt.status();
  StatusOr<Trajectory> est = LoadTrajectory(options_.est, options_.format);
  if (!est.ok()) return est.status();
  StatusOr<AteResult> ate = ComputeAte(*gt, *est, options_.ate);
  if (!ate.ok()) return ate.status();
  if (ate->matches.size() < kMinMeaningfulPoses) {
    // The alignment has 6 (7 with scale) degrees of freedom: it fits one
    // to three poses (almost) exactly, and ATE ~ 0 says nothing.
    observer->OnWarning("only " + std::to_string(ate->matches.size()) +
                        " matched pose(s); the ATE of fewer than " +
                        std::to_string(kMinMeaningfulPoses) +
                        " is mostly absorbed by the alignment and says "
                        "little");
  }

  *gt_from_est = ate->gt_from_est_views;
  const double scale = ate->gt_from_est.scale;
  text << "ground truth:  " << options_.gt << " (" << gt->size() << " poses)\n"
       << "estimate:      " << options_.est << " (" << ate->num_est
       << " valid poses, " << ate->num_est_invalid << " invalid)\n"
       << "matched:       " << ate->matches.size() << " poses within "
       << FormatDouble(options_.ate.max_difference) << " s\n"
       << "alignment:     "
       << (options_.ate.estimate_scale
               ? "similarity (Umeyama), scale " + FormatDouble(scale, 9)
               : std::string("rigid (Horn), no scale"))
       << "\n\n"
       << StatsHeader("ATE") << StatsRow("  translation [m]", ate->translation);
  result->json["ground_truth"] = {{"path", options_.gt}, {"poses", gt->size()}};
  result->json["estimate"] = {{"path", options_.est},
                              {"valid_poses", ate->num_est},
                              {"invalid_poses", ate->num_est_invalid}};
  result->json["ate"] = StatsJson(ate->translation);
  result->json["ate"]["matched"] = ate->matches.size();
  result->json["ate"]["max_difference"] = options_.ate.max_difference;
  result->json["ate"]["scale"] = scale;
  result->json["ate"]["scale_estimated"] = options_.ate.estimate_scale;

  text << "\n" << StatsHeader("RPE");
  result->json["rpe"] = nlohmann::json::array();
  std::optional<RpeResult> first_rpe;
  for (RpeOptions options : options_.rpe) {
    if (options_.ate.estimate_scale) options.scale = scale;
    StatusOr<RpeResult> rpe = ComputeRpe(*gt, *est, options);
    const std::string name =
        options.all_pairs ? std::string("all pairs") : DeltaName(options);
    nlohmann::json entry = {{"delta", options.delta},
                            {"unit", RpeUnitName(options.unit)},
                            {"all_pairs", options.all_pairs}};
    if (!rpe.ok()) {
      // A default delta the data is too short for is reported, not fatal;
      // one the user asked for is.
      if (options_.explicit_delta || options.all_pairs) {
        return rpe.status();
      }
      text << "  " << name << ": not available: " << rpe.status().message()
           << "\n";
      entry["error"] = rpe.status().message();
      result->json["rpe"].push_back(entry);
      continue;
    }
    text << StatsRow("  " + name + " trans [m]", rpe->translation)
         << StatsRow("  " + name + " rot [deg]", rpe->rotation);
    if (!first_rpe) first_rpe = *rpe;
    entry["pairs"] = rpe->pairs.size();
    entry["translation"] = StatsJson(rpe->translation);
    entry["rotation_deg"] = StatsJson(rpe->rotation);
    result->json["rpe"].push_back(entry);
  }
  result->report.AddSection("Trajectory");
  result->report.AddParagraph(
      std::to_string(ate->matches.size()) + " matched poses; RPE over " +
      (first_rpe ? std::to_string(first_rpe->pairs.size()) + " pairs"
                 : std::string("no pairs (too short)")) +
      (options_.ate.estimate_scale ? "; similarity alignment"
                                   : "; rigid alignment"));
  AddTrajectoryFigures(*gt, *est, *ate, first_rpe ? &*first_rpe : nullptr,
                       &result->report);
  if (!options_.plot.empty()) {
    TrajectoryPlotOptions plot_options;
    plot_options.title = "ATE RMSE " + FormatDouble(ate->translation.rmse, 4) +
                         " m: " + options_.est + " vs " + options_.gt;
    std::string error;
    if (!plot_options.Validate(&error)) return InvalidArgument(error);
    result->plot_svg = RenderTrajectoryPlotSvg(*gt, *est, *ate, plot_options);
    text << "\nplot:          " << options_.plot << "\n";
    result->json["plot"] = options_.plot;
  }
  result->text += text.str();
  return Status::Ok();
}

Status EvaluationController::EvaluateMeshes(
    const std::optional<Similarity>& gt_from_est, EvaluationResult* out) const {
  std::ostringstream text;
  StatusOr<TriangleMesh> estimate = ReadPly(options_.mesh);
  if (!estimate.ok()) return estimate.status();
  StatusOr<TriangleMesh> ground_truth = ReadPly(options_.gt_mesh);
  if (!ground_truth.ok()) return ground_truth.status();
  const bool align = gt_from_est && !options_.mesh_as_is;
  StatusOr<MeshEvalResult> result =
      EvaluateMesh(align ? AlignMesh(*estimate, *gt_from_est) : *estimate,
                   *ground_truth, options_.mesh_eval);
  if (!result.ok()) {
    return DataError(options_.mesh + " vs " + options_.gt_mesh + ": " +
                     result.status().message());
  }
  if (options_.trajectories()) text << "\n";
  text << "mesh:          " << options_.mesh << " ("
       << estimate->vertices.size() << " vertices)\n"
       << "gt mesh:       " << options_.gt_mesh << " ("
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
       << Fixed(result->completeness) << ", F-score " << Fixed(result->f_score)
       << "\n";
  out->report.AddSection("Mesh");
  out->report.AddKeyValues(
      {{"mesh", options_.mesh},
       {"ground-truth mesh", options_.gt_mesh},
       {"accuracy mean / median / max [m]",
        FormatDouble(result->accuracy.mean, 4) + " / " +
            FormatDouble(result->accuracy.median, 4) + " / " +
            FormatDouble(result->accuracy.max, 4)},
       {"completeness within " + FormatDouble(result->threshold) + " m",
        Fixed(result->completeness)},
       {"precision", Fixed(result->precision)},
       {"F-score", Fixed(result->f_score)}});
  out->json["mesh"] = {
      {"path", options_.mesh},
      {"gt_path", options_.gt_mesh},
      {"aligned_by_views", align},
      {"threshold", result->threshold},
      {"accuracy", StatsJson(result->accuracy)},
      {"completeness_distance", StatsJson(result->completeness_distance)},
      {"precision", result->precision},
      {"completeness", result->completeness},
      {"f_score", result->f_score},
      {"gt_samples", result->num_gt_samples}};
  out->text += text.str();
  return Status::Ok();
}

StatusOr<EvaluationResult> EvaluationController::Run(
    EvaluationObserver* observer) const {
  std::string error;
  if (!options_.Validate(&error)) return InvalidArgument(error);
  EvaluationObserver quiet;
  if (observer == nullptr) observer = &quiet;
  EvaluationResult result;
  result.report = HtmlReport("bundlekit eval: " +
                             (options_.trajectories()
                                  ? options_.est + " vs " + options_.gt
                                  : options_.mesh + " vs " + options_.gt_mesh));
  // The alignment of the cameras' views (AteResult::gt_from_est_views),
  // applied to the mesh (unless mesh_as_is).
  std::optional<Similarity> gt_from_est;
  if (options_.trajectories()) {
    BUNDLE_RETURN_IF_ERROR(
        EvaluateTrajectories(observer, &result, &gt_from_est));
  }
  if (options_.meshes()) {
    BUNDLE_RETURN_IF_ERROR(EvaluateMeshes(gt_from_est, &result));
  }
  return result;
}

}  // namespace bundle
