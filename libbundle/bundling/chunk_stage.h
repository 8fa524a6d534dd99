// The chunk stage of the bundler (BundleFusion, Dai et al., TOG 2017, sec.
// 4.1-4.2), over the frames of one chunk:
//  1. every pair of usable frames is matched and filtered (MatchFramePairs
//     over ChunkPairs);
//  2. initial poses are chained from the Kabsch estimates of the pairs
//     (nearest earlier accepted frame); a frame with depth but no keypoint
//     match is aligned by ICP to the nearest earlier placed frame
//     (bundling.icp_fallback) and tied to it by virtual correspondences and
//     a dense pair;
//  3. with frames.depth_timing.compensate the chained poses give the camera
//     motion around each frame, and its keypoints' points and dense cache
//     are moved from the depth image's time to the colour image's
//     (frames/depth_timing.h; the offset corrected by offset_correction_s,
//     which the bundler's pilot sets, depth_offset.h);
//  4. the chunk is solved (sparse + dense depth, weight schedule per GN
//     step); after each solve the pair with the largest max residual above
//     local.max_residual loses its correspondences and the solve repeats; a
//     solve without a usable solution (SolverSummary::IsSolutionUsable) ends
//     it and the chunk keeps the chained Kabsch poses (solution "kabsch");
//  5. the chunk is verified (dense check of every frame against its nearest
//     valid earlier frame, ICP from the optimised relative pose with
//     bundling.icp_verify, connectivity); when it fails the Kabsch-chained
//     solution is tried, and frames failing both are marked invalid;
//  6. its keyframe is its first valid frame with the chunk's keypoints
//     merged into it (keyframe_merge.h).
// The result is a ChunkResult: everything the global stage, propagation and
// refinement need of the chunk.
#ifndef LIBBUNDLE_BUNDLING_CHUNK_STAGE_H_
#define LIBBUNDLE_BUNDLING_CHUNK_STAGE_H_

#include <optional>
#include <string>
#include <vector>

#include "libbundle/bundling/bundling_options.h"
#include "libbundle/bundling/bundling_summary.h"
#include "libbundle/bundling/frame_stage.h"
#include "libbundle/bundling/problem/bundle_problem.h"
#include "libbundle/frames/frame.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/util/status.h"

namespace bundle {

// The chunks of a sequence of num_frames frames: chunk c starts at
// c * (chunk_size - chunk_overlap) and holds up to chunk_size frames; the
// last chunk is the first that reaches the end. Empty for num_frames <= 0.
struct ChunkRange {
  int first_frame = 0;
  int num_frames = 0;
};
std::vector<ChunkRange> PlanChunks(int num_frames,
                                   const BundlingOptions& options);

// A frame the chunk can place: with keypoints, or (ICP fallback) with depth.
bool IsPlaceable(const StageFrame& frame, const BundlingOptions& options);

struct ChunkTimes {
  double frames_s = 0.0;    // the frame stage of its own frames (the caller's)
  double matching_s = 0.0;  // step 1
  // Steps 2-6 (chaining, ICP fallback, depth timing, solve, verification,
  // keyframe merge).
  double chain_solve_verify_s = 0.0;
  double depth_timing_s = 0.0;  // step 3 (part of chain_solve_verify_s)
};

// What the later stages need of one solved chunk.
struct ChunkResult {
  ChunkSummary summary;
  int first_frame = 0;
  int num_frames = 0;
  // Local index of the keyframe; -1: no valid frame (no keyframe).
  int anchor = -1;
  // Per local frame: its pose in the keyframe's camera; nullopt: not placed.
  std::vector<std::optional<Pose3d>> anchor_from_cam;
  // The remaining local correspondences between placed frames, in sequence
  // frame indices (the refinement's chunk terms).
  std::vector<SparseCorrespondence> sparse;
  // The keyframe (keyframe_merge.h); meaningful when anchor >= 0.
  Frame keyframe;
  // Per local frame: why a frame the chunk could have placed was not;
  // empty when placed or not placeable.
  std::vector<std::string> reasons;
  // Frames [first_owned, num_frames) are the chunk's own; the earlier ones
  // it shares with the previous chunk, which reports them (0 for chunk 0,
  // else bundling.chunk_overlap).
  int first_owned = 0;
  // Per local frame, from the frame stage: keypoints with depth, and why
  // the frame is not usable ("" when it is).
  std::vector<int> num_keypoints;
  std::vector<std::string> frame_reasons;
  // The dense caches of the own frames (frame first_owned + q at q), at the
  // colour time (the refinement's dense terms).
  std::vector<DenseFrame> dense;
  ChunkTimes times;
};

class ChunkStage {
 public:
  // `options` must outlive the stage; threads for matching and solving.
  ChunkStage(const BundlingOptions& options, int num_threads)
      : options_(options), num_threads_(num_threads) {}

  // Runs steps 1-6 over *frames, the chunk's frames as the frame stage gave
  // them (chunk number `index`, starting at sequence frame `first_frame`).
  // The result depends on these frames alone, not on other chunks, so
  // chunks can run in any process. *frames is consumed (their dense caches
  // move into the result). InvalidArgument for inconsistent frames
  // (descriptor types); everything else about a frame is in the result.
  // With `matched` (consumed), step 1 is taken from there: the matches
  // OffsetCosts gave for the same frames (matching does not depend on the
  // depth-offset correction).
  StatusOr<ChunkResult> Run(
      int index, int first_frame, std::vector<StageFrame>* frames,
      std::vector<PairCorrespondences>* matched = nullptr) const;

  // The depth-offset pilot of this chunk (depth_offset.h): steps 1-2 over
  // *frames as Run, then DepthOffsetCosts of the chained frames for each of
  // `corrections` (offset_correction_s values, seconds); *matched (may be
  // null) gets step 1's matches. *frames is left as it was. InvalidArgument
  // as Run.
  StatusOr<std::vector<double>> OffsetCosts(
      int index, int first_frame, std::vector<StageFrame>* frames,
      const std::vector<double>& corrections,
      std::vector<PairCorrespondences>* matched = nullptr) const;

 private:
  const BundlingOptions& options_;
  int num_threads_;
};

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_CHUNK_STAGE_H_
