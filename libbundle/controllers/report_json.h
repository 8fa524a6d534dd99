// JSON (and convergence plots) of the summaries the stages report, as
// report.json and the solver commands' outputs print them
// (nlohmann::ordered_json: keys in the order written here).
#ifndef LIBBUNDLE_CONTROLLERS_REPORT_JSON_H_
#define LIBBUNDLE_CONTROLLERS_REPORT_JSON_H_

#include <nlohmann/json.hpp>

#include "libbundle/bundling/bundling_summary.h"
#include "libbundle/eval/svg_chart.h"
#include "libbundle/eval/trajectory_eval.h"
#include "solvers/solver_summary.h"

namespace bundle {

// The summary as JSON: solver, termination, message, iterations, linear
// iterations, initial/final cost, time and, with per_iteration, one object
// per iteration (iteration, cost, gradient_max_norm, step_norm, accepted,
// linear_iterations, lambda, time_s, cumulative_time_s).
nlohmann::ordered_json SolverSummaryJson(const SolverSummary& summary,
                                         bool per_iteration);

// count, rmse, mean, median, std, min, max.
nlohmann::ordered_json ErrorStatsJson(const ErrorStats& stats);

// Pairs, accepted pairs, pairs removed by residual, correspondences after
// each filter stage and the pairs rejected at each stage.
nlohmann::ordered_json CorrespondenceStatsJson(const CorrespondenceStats& c);

// One chunk of the local level: its frames, keyframe, solution, solves.
nlohmann::ordered_json ChunkSummaryJson(const ChunkSummary& chunk);

// A level of the hierarchy (global, refine): counts, solves and, when the
// term weights were estimated, each solve's sigmas, rms, rows and weights.
nlohmann::ordered_json LevelSummaryJson(const LevelSummary& level);

// The depth-offset pilot's finding and what was applied (depth_offset.h),
// milliseconds.
nlohmann::ordered_json DepthTimingJson(const DepthOffsetEstimate& estimate);

// Cost against iteration number (by_time = false) or cumulative time in
// seconds (by_time = true), one point per accepted iteration record
// (iteration 0 is the initial cost, at the time set-up and the first
// evaluation took): the convergence plots of compare, solve and report.html.
ChartSeries ConvergenceSeries(const std::string& name,
                              const SolverSummary& summary, bool by_time);

}  // namespace bundle

#endif  // LIBBUNDLE_CONTROLLERS_REPORT_JSON_H_
