// The depth/colour time offset estimated from the data (frames.depth_timing
// .estimate_offset). The stamps of a recording may be off by a constant:
// a sequence whose depth and colour are truly synchronised but stamped
// 4 ms apart gets its depth "compensated" by 4 ms of motion it never had,
// which doubles the trajectory error. One correction c per sequence is
// estimated: the true depth-minus-colour offset of frame k is
// (depth_timestamp_k - timestamp_k) + c (DepthTimingOptions::
// offset_correction_s).
//
// Cost of a candidate c over one chunk (DepthOffsetCosts): the chunk's
// frames matched and chained (chunk_stage.h steps 1-2, before any
// compensation), each frame's lifted keypoints moved to its colour time
// with the offset dt_k + c and the motion of the chained poses
// (EstimateColorFromDepth, RelocatedKeypointPoints); then every accepted
// pair's relative pose is refit to the moved points (Kabsch) and its
// residuals |cam_i_from_cam_j * p_j - p_i| are summed with a Huber loss
// (kOffsetHuberM). Refitting matters: the chained relative poses are the
// Kabsch fits of the unmoved points, so scored with them fixed the curve
// is pulled to "no relocation" (c = -dt). A wrong c leaves an error that no
// rigid motion absorbs: the relocated point slides along the surface by an
// amount that depends on the ray and the normal.
//
// The pilot (EstimateDepthOffset): up to estimate_pilot_chunks evenly
// spaced chunks of the plan (all when there are fewer), their curves
// summed; the minimum is the vertex of the parabola through the lowest grid
// point and its two neighbours. It is applied when
//   - the lowest point is inside the grid (not at either end),
//   - the parabola's curvature is positive,
//   - |c| > max(min_offset_s, estimate_min_correction_s, 2 * standard
//     error), the standard error being the spread of the pilot chunks' own
//     minima (sample standard deviation / sqrt(chunks)): the estimate is
//     distinguishable from zero by the chunks' disagreement, the noise of
//     the data (at least two chunks with a minimum are needed to judge it),
//     and larger than the estimator's bias, which every chunk shares
//     (measured: up to 1.4 ms on 150-frame hand-held synthetic sequences);
// otherwise c = 0 and the report says which rule failed. The pilot is a
// function of the sequence and the options alone (fixed chunks, ordered
// sums), so every shard and every thread count gets the same c.
#ifndef LIBBUNDLE_BUNDLING_DEPTH_OFFSET_H_
#define LIBBUNDLE_BUNDLING_DEPTH_OFFSET_H_

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "libbundle/bundling/bundling_options.h"
#include "libbundle/bundling/bundling_summary.h"
#include "libbundle/bundling/frame_stage.h"
#include "libbundle/correspondences/correspondence_filter.h"
#include "libbundle/frames/frame.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/status.h"

namespace bundle {

// Huber threshold of the pair residuals of the cost, metres.
constexpr double kOffsetHuberM = 0.01;

// Corrections of the grid around options.offset_correction_s (seconds):
// offset_correction_s + i * estimate_step_s for
// i = -n..n, n = round(estimate_max_correction_s / estimate_step_s).
std::vector<double> OffsetCandidates(const DepthTimingOptions& options);

// The cost of each of `corrections` (absolute values of offset_correction_s,
// seconds) over chained chunk frames: frames[k] placed at
// world_from_cam[k] (nullopt: not placed), pairs (frame indices into
// `frames`) with their accepted correspondences. Deterministic for any
// num_threads.
std::vector<double> DepthOffsetCosts(
    const std::vector<Frame>& frames,
    const std::vector<std::optional<Pose3d>>& world_from_cam,
    const std::vector<const PairCorrespondences*>& pairs,
    const DepthTimingOptions& options, const std::vector<double>& corrections,
    int num_threads);

// Minimum of a cost curve sampled at corrections first_s + i * step_s.
struct CurveMinimum {
  bool inside = false;        // the lowest sample is not at either end
  double correction_s = 0.0;  // parabola vertex (the lowest sample if not)
  double curvature = 0.0;     // second difference / step^2 at the lowest sample
  double cost = 0.0;          // parabola value at the vertex
};
// The curve must have >= 1 sample (CHECKed).
CurveMinimum FindCurveMinimum(const std::vector<double>& cost, double first_s,
                              double step_s);

// DepthOffsetEstimate (what the pilot found and did) is in
// bundling_summary.h.

// Decides from the summed curve and the pilot chunks' minima (seconds) by
// the rules of the file comment; fills the estimate fields of *estimate.
void DecideDepthOffset(const std::vector<double>& summed_cost,
                       const std::vector<double>& chunk_minima,
                       const DepthTimingOptions& options,
                       DepthOffsetEstimate* estimate);

// The pilot over the first num_frames frames of `reader` with `options`
// (estimated only with depth_timing.compensate and estimate_offset; else
// the stamped offset and why not). InvalidArgument as the chunk stage;
// Cancelled after SIGINT/SIGTERM (checked before each pilot chunk). With
// pilot_chunks, what the pilot computed of each of its chunks is left there
// by chunk index: neither the frame stage nor the matching depends on the
// correction, so the chunk stages reuse them (ChunkStage::Run's `matched`).
struct PilotChunk {
  std::vector<StageFrame> frames;
  std::vector<PairCorrespondences> matched;
};
StatusOr<DepthOffsetEstimate> EstimateDepthOffset(
    const SequenceReader& reader, const BundlingOptions& options,
    int num_frames, int num_threads,
    std::map<int, PilotChunk>* pilot_chunks = nullptr);

// `options` with frames.depth_timing.offset_correction_s set to
// estimate.applied_correction_s.
BundlingOptions WithDepthOffset(const BundlingOptions& options,
                                const DepthOffsetEstimate& estimate);

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_DEPTH_OFFSET_H_
