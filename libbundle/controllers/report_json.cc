#include "libbundle/controllers/report_json.h"

namespace bundle {
namespace {

using Json = nlohmann::ordered_json;

Json SolvesJson(const std::vector<SolverSummary>& solves) {
  Json j = Json::array();
  for (const SolverSummary& s : solves)
    j.push_back(SolverSummaryJson(s, false));
  return j;
}

Json TermWeightJson(const TermWeightEstimate& e) {
  const TermSigmas& s = e.sigmas;
  return {{"sigma",
           {{"sparse", s.sparse}, {"depth_m", s.depth}, {"color", s.color}}},
          {"rms",
           {{"sparse", s.sparse_rms},
            {"depth_m", s.depth_rms},
            {"color", s.color_rms}}},
          {"rows",
           {{"sparse", s.sparse_rows},
            {"depth", s.depth_rows},
            {"color", s.color_rows}}},
          {"weight",
           {{"sparse", e.sparse_weight},
            {"depth", e.depth_weight},
            {"color", e.color_weight}}}};
}

}  // namespace

Json SolverSummaryJson(const SolverSummary& s, bool per_iteration) {
  Json j;
  j["solver"] = s.solver;
  j["termination"] = TerminationTypeName(s.termination);
  j["message"] = s.message;
  j["iterations"] = s.iterations;
  j["linear_iterations"] = s.total_linear_iterations;
  j["initial_cost"] = s.initial_cost;
  j["final_cost"] = s.final_cost;
  j["non_finite_steps"] = s.num_non_finite_steps;
  j["time_s"] = s.total_time_s;
  if (per_iteration) {
    Json iterations = Json::array();
    for (const IterationSummary& it : s.per_iteration) {
      Json i;
      i["iteration"] = it.iteration;
      i["cost"] = it.cost;
      i["gradient_max_norm"] = it.gradient_max_norm;
      i["step_norm"] = it.step_norm;
      i["accepted"] = it.step_accepted;
      i["linear_iterations"] = it.linear_iterations;
      i["lambda"] = it.lambda;
      i["time_s"] = it.time_s;
      i["cumulative_time_s"] = it.cumulative_time_s;
      iterations.push_back(i);
    }
    j["per_iteration"] = iterations;
  }
  return j;
}

Json ErrorStatsJson(const ErrorStats& e) {
  return {{"count", e.count},   {"rmse", e.rmse}, {"mean", e.mean},
          {"median", e.median}, {"std", e.std},   {"min", e.min},
          {"max", e.max}};
}

Json CorrespondenceStatsJson(const CorrespondenceStats& c) {
  Json j;
  j["pairs"] = c.num_pairs;
  j["accepted_pairs"] = c.num_accepted;
  j["removed_by_residual"] = c.num_removed_by_residual;
  j["correspondences"] = {{"raw", c.counts.raw},
                          {"kabsch", c.counts.kabsch},
                          {"degenerate", c.counts.degenerate},
                          {"surface_area", c.counts.surface_area},
                          {"dense_verify", c.counts.dense_verify}};
  Json rejected = Json::object();
  for (const auto& [stage, n] : c.rejected_at) rejected[stage] = n;
  j["rejected_pairs_at"] = rejected;
  return j;
}

Json ChunkSummaryJson(const ChunkSummary& c) {
  Json j;
  j["index"] = c.index;
  j["frames"] = {c.first_frame, c.last_frame};
  j["keyframe"] = c.keyframe;
  j["valid_frames"] = c.num_valid_frames;
  j["keyframe_features"] = c.num_keyframe_features;
  j["solution"] = c.solution;
  j["icp_fallback_frames"] = c.num_icp_fallback;
  if (!c.message.empty()) j["message"] = c.message;
  j["max_residual_m"] = c.max_residual;
  j["correspondences"] = CorrespondenceStatsJson(c.correspondences);
  j["solves"] = SolvesJson(c.solves);
  return j;
}

Json LevelSummaryJson(const LevelSummary& l) {
  Json j;
  j["poses"] = l.num_poses;
  j["sparse_correspondences"] = l.num_sparse;
  j["dense_pairs"] = l.num_dense_pairs;
  j["max_residual_m"] = l.max_residual;
  j["applied"] = l.applied;
  if (!l.message.empty()) j["message"] = l.message;
  j["correspondences"] = CorrespondenceStatsJson(l.correspondences);
  j["solves"] = SolvesJson(l.solves);
  if (!l.term_weights.empty()) {
    Json estimates = Json::array();
    for (const TermWeightEstimate& e : l.term_weights) {
      estimates.push_back(TermWeightJson(e));
    }
    j["term_weights"] = estimates;
  }
  return j;
}

Json DepthTimingJson(const DepthOffsetEstimate& e) {
  Json j;
  j["stamped_offset_ms"] = 1e3 * e.stamped_offset_s;
  j["configured_correction_ms"] = 1e3 * e.configured_correction_s;
  j["estimated"] = e.estimated;
  if (e.estimated) {
    j["estimated_correction_ms"] = 1e3 * e.estimated_correction_s;
    j["standard_error_ms"] = 1e3 * e.standard_error_s;
    j["cost_drop"] = e.cost_drop;
  }
  j["applied"] = e.applied;
  j["applied_correction_ms"] = 1e3 * e.applied_correction_s;
  j["pilot_chunks"] = e.num_pilot_chunks;
  j["pilot_s"] = e.seconds;
  j["reason"] = e.reason;
  return j;
}

ChartSeries ConvergenceSeries(const std::string& name,
                              const SolverSummary& summary, bool by_time) {
  ChartSeries series;
  series.name = name;
  series.markers = !by_time || summary.per_iteration.size() <= 60;
  for (const IterationSummary& it : summary.per_iteration) {
    if (!it.step_accepted && it.iteration > 0) continue;
    series.points.emplace_back(
        by_time ? it.cumulative_time_s : static_cast<double>(it.iteration),
        it.cost);
  }
  return series;
}

}  // namespace bundle
