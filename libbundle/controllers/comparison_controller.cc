#include "libbundle/controllers/comparison_controller.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <tuple>
#include <utility>

#include "libbundle/controllers/report_json.h"
#include "libbundle/io/bundle_problem_io.h"
#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"
#include "libbundle/util/validation.h"
#include "solvers/solver.h"

namespace bundle {
namespace {

using Json = nlohmann::ordered_json;

std::string Cell(double value, int digits) {
  return FormatDouble(value, digits);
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

Json ReferenceJson(const ComparisonReference& reference) {
  const ReferenceSummary& ref = reference.summary;
  Json j;
  j["loss"] = reference.loss;
  j["converged"] = ref.converged;
  j["cost"] = ref.cost;
  j["gradient_max_norm"] = ref.gradient_max_norm;
  j["smooth_gradient_max_norm"] = ref.smooth_gradient_max_norm;
  j["fixed_point"] = ref.fixed_point;
  j["frozen_optimum_cost"] = ref.frozen_optimum_cost;
  j["association_resolution"] = ref.association_resolution;
  j["rows_switching_at_frozen_optimum"] = ref.last_frozen_changes;
  // The live solve alone (the reference before the frozen rounds).
  j["live_cost"] = ref.live.final_cost;
  j["live_iterations"] = ref.live.iterations;
  j["live_termination"] = TerminationTypeName(ref.live.termination);
  j["frozen_rounds"] = ref.frozen.size();
  j["association_changes"] = ref.association_changes;
  j["dense_rows"] = ref.num_dense_rows;
  j["time_s"] = ref.total_time_s;
  j["message"] = ref.message;
  return j;
}

// Starts every solve from the same poses.
void ResetToStart(ComparisonProblem* p) {
  for (int i = 0; i < p->problem.NumPoses(); ++i) {
    p->problem.SetPose(i, p->initial[i]);
  }
}

TrajectoryErrors Evaluate(const ComparisonResult& r,
                          const std::vector<Pose3d>& poses) {
  TrajectoryErrors e;
  if (!r.problem.has_ground_truth) return e;
  const Trajectory gt = r.ValidGroundTruth();
  const Trajectory est = r.Stamped(poses);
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

}  // namespace

bool SolverConfig::Validate(std::string* error) const {
  if (!(cost_tolerance >= 0.0)) {
    return ValidationError(error, "compare.cost_tolerance", cost_tolerance,
                           "must be >= 0");
  }
  return solver.Validate(error);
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

bool IsBundleProblemFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  return in.read(magic, 8) && std::string(magic, 8) == "BNDLPROB";
}

StatusOr<ComparisonProblem> BuildComparisonProblem(
    const SequenceReader& reader, const BundlingOptions& options,
    const BundlingRunOptions& run, const std::string& source) {
  Timer timer;
  StatusOr<BundlingResult> result = RunBundling(reader, options, run);
  if (!result.ok()) return result.status();
  ComparisonProblem out;
  out.source = source;
  out.bundling_s = timer.ElapsedSeconds();
  out.problem = std::move(result->global_problem);
  out.initial = result->global_initial_poses;
  if (out.problem.NumPoses() < 2) {
    return DataError(source + ": the global keyframe problem has " +
                     std::to_string(out.problem.NumPoses()) +
                     " pose(s); nothing to compare (use more frames)");
  }
  for (const int frame : result->global_problem_frames) {
    const FrameInfo& info = reader.Frame(frame);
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

StatusOr<ComparisonProblem> ReadComparisonProblem(const std::string& path) {
  StatusOr<BundleProblem> problem = ReadBundleProblem(path);
  if (!problem.ok()) return problem.status();
  ComparisonProblem out;
  out.source = path;
  out.from_file = true;
  out.problem = std::move(*problem);
  out.initial = out.problem.Poses();
  for (int i = 0; i < out.problem.NumPoses(); ++i) {
    out.timestamps.push_back(i);
  }
  return out;
}

const ReferenceSummary* ComparisonResult::ReferenceOf(
    const ComparisonRow& row) const {
  return row.reference < 0 ? nullptr : &references[row.reference].summary;
}

double ComparisonResult::RelativeGap(const ComparisonRow& r) const {
  const ReferenceSummary* reference = ReferenceOf(r);
  if (reference == nullptr) return 0.0;
  return (r.summary.final_cost - reference->cost) /
         std::max(reference->cost, 1e-300);
}

namespace {

bool WithinTolerance(const ComparisonResult& result, const ComparisonRow& r) {
  return std::abs(result.RelativeGap(r)) <= r.config.cost_tolerance;
}

}  // namespace

std::string ComparisonResult::FlagReason(const ComparisonRow& r) const {
  const ReferenceSummary* reference = ReferenceOf(r);
  if (reference == nullptr || WithinTolerance(*this, r)) return "";
  const double gap = RelativeGap(r);
  const std::string tolerance = FormatDouble(r.config.cost_tolerance, 3);
  std::string reason;
  if (gap < 0.0) {
    reason = "below the reference by " + FormatDouble(-gap, 3) + " > " +
             tolerance + ": ";
    if (!reference->converged) {
      reason += "the reference is not converged";
    } else if (!reference->fixed_point &&
               -gap <= reference->association_resolution) {
      reason += "within the resolution " +
                FormatDouble(reference->association_resolution, 3) +
                " of the piecewise dense energy (another set of switched "
                "rows)";
    } else {
      reason += "another local minimum of the piecewise dense energy";
    }
    return reason;
  }
  reason = "gap " + FormatDouble(gap, 3) + " > " + tolerance + ": ";
  const double live = reference->live.final_cost;
  if (reference->cost < live &&
      std::abs(r.summary.final_cost - live) <= r.config.cost_tolerance * live) {
    return reason +
           "at the reference's live-association optimum (its first stage); "
           "the reference's frozen rounds found a lower piece of the "
           "piecewise dense energy that a solver of the live energy does not "
           "reach";
  }
  if (!reference->fixed_point && gap <= reference->association_resolution) {
    reason += "within the resolution " +
              FormatDouble(reference->association_resolution, 3) +
              " of the piecewise dense energy (" +
              std::to_string(reference->last_frozen_changes) +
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
  const SolverOptions& o = r.config.solver;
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
  if (!reference->converged) reason += "; the reference is not converged";
  return reason;
}

int ComparisonResult::NumFlagged() const {
  int flagged = 0;
  for (const ComparisonRow& r : rows) flagged += FlagReason(r).empty() ? 0 : 1;
  return flagged;
}

std::vector<std::string> ComparisonResult::TableHeader() const {
  std::vector<std::string> h = {"config",     "solver",       "linear",
                                "loss",       "termination",  "iterations",
                                "linear_its", "initial_cost", "final_cost"};
  if (with_reference) {
    h.push_back("reference_cost");
    h.push_back("relative_gap");
    h.push_back("tolerance");
  }
  h.push_back("time_s");
  if (problem.has_ground_truth) {
    h.push_back("ate_rmse_m");
    h.push_back("rpe_trans_rmse_m");
    h.push_back("rpe_rot_rmse_deg");
  }
  if (with_reference) h.push_back("flag");
  return h;
}

std::vector<std::vector<std::string>> ComparisonResult::TableCells() const {
  std::vector<std::vector<std::string>> cells;
  for (const ComparisonRow& r : rows) {
    std::vector<std::string> c = {
        r.config.name,
        SolverTypeName(r.config.solver.type),
        LinearSolverName(r.config.solver),
        LossName(r.config.solver),
        TerminationTypeName(r.summary.termination),
        std::to_string(r.summary.iterations),
        std::to_string(r.summary.total_linear_iterations),
        Cell(r.summary.initial_cost, 9),
        Cell(r.summary.final_cost, 9)};
    if (with_reference) {
      c.push_back(Cell(ReferenceOf(r)->cost, 9));
      c.push_back(Cell(RelativeGap(r), 3));
      c.push_back(Cell(r.config.cost_tolerance, 3));
    }
    c.push_back(Cell(r.summary.total_time_s, 4));
    if (problem.has_ground_truth) {
      c.push_back(r.errors.ate_ok ? Cell(r.errors.ate.translation.rmse, 4)
                                  : "-");
      c.push_back(r.errors.rpe_ok ? Cell(r.errors.rpe.translation.rmse, 4)
                                  : "-");
      c.push_back(r.errors.rpe_ok ? Cell(r.errors.rpe.rotation.rmse, 4) : "-");
    }
    if (with_reference) {
      const std::string reason = FlagReason(r);
      c.push_back(reason.empty() ? "ok" : "FLAG: " + reason);
    }
    cells.push_back(std::move(c));
  }
  return cells;
}

Trajectory ComparisonResult::Stamped(const std::vector<Pose3d>& poses) const {
  Trajectory t;
  for (size_t i = 0; i < poses.size(); ++i) {
    t.push_back({problem.timestamps[i], poses[i], true});
  }
  return t;
}

Trajectory ComparisonResult::ValidGroundTruth() const {
  Trajectory gt;
  for (const StampedPose& g : problem.ground_truth) {
    if (g.valid) gt.push_back(g);
  }
  return gt;
}

nlohmann::ordered_json ComparisonResult::ToJson() const {
  const BundleProblem& p = problem.problem;
  Json json;
  json["input"] = problem.source;
  json["input_kind"] = problem.from_file ? "problem" : "sequence";
  json["problem"] = {{"poses", p.NumPoses()},
                     {"sparse_correspondences", p.sparse().size()},
                     {"dense_pairs", p.dense_pairs().size()},
                     {"has_ground_truth", problem.has_ground_truth}};
  if (!problem.from_file) json["bundling_s"] = problem.bundling_s;
  json["initial"] = ErrorsJson(initial);
  if (with_reference) {
    Json refs = Json::array();
    for (const ComparisonReference& r : references) {
      refs.push_back(ReferenceJson(r));
    }
    json["references"] = refs;
  }
  Json results = Json::array();
  for (const ComparisonRow& r : rows) {
    Json j;
    j["config"] = r.config.name;
    j["source"] = r.config.source;
    j["solver"] = SolverTypeName(r.config.solver.type);
    j["linear_solver"] = LinearSolverName(r.config.solver);
    j["loss"] = LossName(r.config.solver);
    j["cost_tolerance"] = r.config.cost_tolerance;
    if (with_reference) {
      j["reference_cost"] = ReferenceOf(r)->cost;
      j["relative_gap"] = RelativeGap(r);
      j["within_tolerance"] = WithinTolerance(*this, r);
      j["reference_converged"] = ReferenceOf(r)->converged;
      j["flag"] = FlagReason(r);
    }
    j["summary"] = SolverSummaryJson(r.summary, true);
    j["evaluation"] = ErrorsJson(r.errors);
    results.push_back(j);
  }
  json["results"] = results;
  return json;
}

ComparisonResult ComparisonController::Run(
    ComparisonProblem problem, const std::vector<SolverConfig>& configs,
    ComparisonObserver* observer) const {
  ComparisonObserver quiet;
  if (observer == nullptr) observer = &quiet;
  ComparisonResult result;
  result.problem = std::move(problem);
  result.with_reference = with_reference_;
  result.initial = Evaluate(result, result.problem.initial);
  ComparisonProblem& p = result.problem;
  // The reference of each distinct loss: (override, type, scale) -> index.
  std::map<std::tuple<bool, int, double>, int> reference_of_loss;
  for (const SolverConfig& config : configs) {
    ComparisonRow row;
    row.config = config;
    const SolverOptions& o = config.solver;
    if (with_reference_) {
      const auto key = std::make_tuple(
          o.override_loss, o.override_loss ? static_cast<int>(o.loss.type) : -1,
          o.override_loss ? o.loss.scale : 0.0);
      auto it = reference_of_loss.find(key);
      if (it == reference_of_loss.end()) {
        ResetToStart(&p);
        BundleReferenceOptions options;
        options.solver = ReferenceSolverOptions(o);
        result.references.push_back(
            {LossName(o), SolveReference(options, &p.problem)});
        it = reference_of_loss
                 .emplace(key, static_cast<int>(result.references.size()) - 1)
                 .first;
        observer->OnReference(result.references.back());
      }
      row.reference = it->second;
    }
    ResetToStart(&p);
    NllsProblem nlls = p.problem.BuildNllsProblem();
    row.summary = Solve(o, &nlls);
    row.poses = p.problem.Poses();
    row.errors = Evaluate(result, row.poses);
    observer->OnSolved(row);
    result.rows.push_back(std::move(row));
  }
  ResetToStart(&p);
  return result;
}

}  // namespace bundle
