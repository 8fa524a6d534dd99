#include "libbundle/bundling/depth_offset.h"

#include <algorithm>
#include <cmath>

#include <glog/logging.h>

#include "libbundle/bundling/chunk_stage.h"
#include "libbundle/bundling/frame_stage.h"
#include "libbundle/frames/depth_timing.h"
#include "libbundle/geometry/alignment.h"
#include "libbundle/util/interrupt.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"

namespace bundle {
namespace {

double Huber(double squared, double delta) {
  if (squared <= delta * delta) return squared;
  return 2.0 * delta * std::sqrt(squared) - delta * delta;
}

// The cost of one correction (see the file comment).
double CostAt(const std::vector<Frame>& frames,
              const std::vector<std::optional<Pose3d>>& world_from_cam,
              const std::vector<const PairCorrespondences*>& pairs,
              const DepthTimingOptions& options, double correction) {
  DepthTimingOptions timing = options;
  timing.compensate = true;
  timing.offset_correction_s = correction;
  const int n = static_cast<int>(frames.size());
  std::vector<const Frame*> timed(n);
  for (int k = 0; k < n; ++k) timed[k] = &frames[k];
  const std::vector<std::optional<Pose3d>> color_from_depth =
      EstimateColorFromDepth(timed, world_from_cam, timing);
  std::vector<std::vector<Vector3d>> points(n);
  for (int k = 0; k < n; ++k) {
    if (!world_from_cam[k]) continue;
    points[k] = RelocatedKeypointPoints(
        frames[k], color_from_depth[k].value_or(Pose3d::Identity()), timing);
  }
  double cost = 0.0;
  std::vector<Vector3d> source, target;
  for (const PairCorrespondences* pair : pairs) {
    const int i = pair->frame_i, j = pair->frame_j;
    if (!world_from_cam[i] || !world_from_cam[j]) continue;
    source.clear();
    target.clear();
    for (const Correspondence& c : pair->correspondences) {
      source.push_back(points[j][c.keypoint_j]);
      target.push_back(points[i][c.keypoint_i]);
    }
    Pose3d i_from_j = world_from_cam[i]->Inverse() * *world_from_cam[j];
    if (!AlignRigid(source, target, &i_from_j)) continue;
    for (size_t q = 0; q < source.size(); ++q) {
      cost += Huber((i_from_j * source[q] - target[q]).squaredNorm(),
                    kOffsetHuberM);
    }
  }
  return cost;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  double median = values[mid];
  if (values.size() % 2 == 0) {
    median = 0.5 *
             (median + *std::max_element(values.begin(), values.begin() + mid));
  }
  return median;
}

// Up to `wanted` evenly spaced chunk indices of `num_chunks`, in order.
std::vector<int> PilotChunks(int num_chunks, int wanted) {
  std::vector<int> chunks;
  const int count = std::min(num_chunks, wanted);
  for (int i = 0; i < count; ++i) {
    chunks.push_back(
        static_cast<int>((2LL * i + 1) * num_chunks / (2 * count)));
  }
  return chunks;
}

}  // namespace

std::vector<double> OffsetCandidates(const DepthTimingOptions& options) {
  const int n = static_cast<int>(
      std::lround(options.estimate_max_correction_s / options.estimate_step_s));
  std::vector<double> candidates;
  for (int i = -n; i <= n; ++i) {
    candidates.push_back(options.offset_correction_s +
                         i * options.estimate_step_s);
  }
  return candidates;
}

std::vector<double> DepthOffsetCosts(
    const std::vector<Frame>& frames,
    const std::vector<std::optional<Pose3d>>& world_from_cam,
    const std::vector<const PairCorrespondences*>& pairs,
    const DepthTimingOptions& options, const std::vector<double>& corrections,
    int num_threads) {
  std::vector<double> costs(corrections.size(), 0.0);
  if (frames.size() != world_from_cam.size()) return costs;
  ParallelFor(
      0, static_cast<int64_t>(corrections.size()), num_threads, [&](int64_t c) {
        costs[c] =
            CostAt(frames, world_from_cam, pairs, options, corrections[c]);
      });
  return costs;
}

CurveMinimum FindCurveMinimum(const std::vector<double>& cost, double first_s,
                              double step_s) {
  CHECK(!cost.empty());
  const int n = static_cast<int>(cost.size());
  const int low = static_cast<int>(std::min_element(cost.begin(), cost.end()) -
                                   cost.begin());
  CurveMinimum minimum;
  minimum.correction_s = first_s + low * step_s;
  minimum.cost = cost[low];
  if (low == 0 || low == n - 1) return minimum;
  minimum.inside = true;
  const double left = cost[low - 1], right = cost[low + 1];
  const double second = left - 2.0 * cost[low] + right;
  minimum.curvature = second / (step_s * step_s);
  if (second > 0.0) {
    const double shift = 0.5 * (left - right) / second;  // in steps, |.| <= 0.5
    minimum.correction_s += shift * step_s;
    minimum.cost = cost[low] - 0.25 * (left - right) * shift;
  }
  return minimum;
}

void DecideDepthOffset(const std::vector<double>& summed_cost,
                       const std::vector<double>& chunk_minima,
                       const DepthTimingOptions& options,
                       DepthOffsetEstimate* estimate) {
  const std::vector<double> candidates = OffsetCandidates(options);
  CHECK_EQ(summed_cost.size(), candidates.size());
  const double configured = options.offset_correction_s;
  estimate->configured_correction_s = configured;
  estimate->applied_correction_s = configured;
  const CurveMinimum minimum = FindCurveMinimum(summed_cost, candidates.front(),
                                                options.estimate_step_s);
  const double at_configured = summed_cost[summed_cost.size() / 2];
  estimate->estimated = true;
  estimate->estimated_correction_s = minimum.correction_s - configured;
  estimate->cost_drop = at_configured > 0.0
                            ? (at_configured - minimum.cost) / at_configured
                            : 0.0;
  const int m = static_cast<int>(chunk_minima.size());
  if (m >= 2) {
    double mean = 0.0;
    for (double c : chunk_minima) mean += c;
    mean /= m;
    double variance = 0.0;
    for (double c : chunk_minima) variance += (c - mean) * (c - mean);
    estimate->standard_error_s = std::sqrt(variance / (m - 1) / m);
  }
  const double c = estimate->estimated_correction_s;
  const double threshold =
      std::max({options.min_offset_s, options.estimate_min_correction_s,
                2.0 * estimate->standard_error_s});
  const std::string numbers =
      "estimate " + FormatDouble(1e3 * c, 3) + " ms +- " +
      FormatDouble(1e3 * estimate->standard_error_s, 3) + " ms over " +
      std::to_string(m) + " chunk minima, cost drop " +
      FormatDouble(100.0 * estimate->cost_drop, 3) + " %";
  if (!minimum.inside) {
    estimate->reason =
        "not applied: the cost is lowest at the end of the "
        "grid (+-estimate_max_correction_s); " +
        numbers;
  } else if (!(minimum.curvature > 0.0)) {
    estimate->reason =
        "not applied: the cost curve is not convex at its "
        "minimum; " +
        numbers;
  } else if (m < 2) {
    estimate->reason =
        "not applied: fewer than 2 pilot chunks with a "
        "minimum, no spread to judge the estimate; " +
        numbers;
  } else if (!(std::abs(c) > threshold)) {
    estimate->reason =
        "not applied: |estimate| <= " + FormatDouble(1e3 * threshold, 3) +
        " ms (the largest of min_offset_s, estimate_min_correction_s "
        "and 2 standard errors); " +
        numbers;
  } else {
    estimate->applied = true;
    estimate->applied_correction_s = configured + c;
    estimate->reason = "applied: " + numbers;
  }
}

StatusOr<DepthOffsetEstimate> EstimateDepthOffset(
    const SequenceReader& reader, const BundlingOptions& options,
    int num_frames, int num_threads, std::map<int, PilotChunk>* pilot_chunks) {
  Timer timer;
  DepthOffsetEstimate estimate;
  const DepthTimingOptions& timing = options.front_end.frames.depth_timing;
  std::vector<double> stamped;
  for (int i = 0; i < num_frames; ++i) {
    stamped.push_back(reader.Frame(i).depth_timestamp -
                      reader.Frame(i).timestamp);
  }
  estimate.stamped_offset_s = Median(stamped);
  estimate.configured_correction_s = timing.offset_correction_s;
  estimate.applied_correction_s = timing.offset_correction_s;
  if (!timing.compensate || !timing.estimate_offset) {
    estimate.reason = !timing.compensate
                          ? "not estimated: compensate is off"
                          : "not estimated: estimate_offset is off";
    return estimate;
  }
  const std::vector<ChunkRange> plan = PlanChunks(num_frames, options);
  const std::vector<double> candidates = OffsetCandidates(timing);
  const FrameStage frame_stage(reader, options);
  const ChunkStage chunk_stage(options, num_threads);
  std::vector<double> summed(candidates.size(), 0.0);
  std::vector<double> chunk_minima;
  for (int c : PilotChunks(static_cast<int>(plan.size()),
                           timing.estimate_pilot_chunks)) {
    BUNDLE_RETURN_IF_ERROR(CheckInterrupt("before chunk " + std::to_string(c) +
                                          " of bundling (its depth-offset "
                                          "pilot)"));
    std::vector<StageFrame> frames = frame_stage.RunRange(
        plan[c].first_frame, plan[c].num_frames, num_threads);
    std::vector<PairCorrespondences> matched;
    StatusOr<std::vector<double>> cost = chunk_stage.OffsetCosts(
        c, plan[c].first_frame, &frames, candidates, &matched);
    if (!cost.ok()) return cost.status();
    ++estimate.num_pilot_chunks;
    if (pilot_chunks != nullptr) {
      (*pilot_chunks)[c] = {std::move(frames), std::move(matched)};
    }
    if (!(*std::max_element(cost->begin(), cost->end()) > 0.0)) continue;
    for (size_t q = 0; q < candidates.size(); ++q) summed[q] += (*cost)[q];
    const CurveMinimum minimum =
        FindCurveMinimum(*cost, candidates.front(), timing.estimate_step_s);
    chunk_minima.push_back(minimum.correction_s - timing.offset_correction_s);
  }
  estimate.corrections_s = candidates;
  estimate.cost = summed;
  if (chunk_minima.empty()) {
    estimate.reason = "not estimated: no pilot chunk had matched pairs";
  } else {
    DecideDepthOffset(summed, chunk_minima, timing, &estimate);
  }
  estimate.seconds = timer.ElapsedSeconds();
  return estimate;
}

BundlingOptions WithDepthOffset(const BundlingOptions& options,
                                const DepthOffsetEstimate& estimate) {
  BundlingOptions corrected = options;
  corrected.front_end.frames.depth_timing.offset_correction_s =
      estimate.applied_correction_s;
  return corrected;
}

}  // namespace bundle
