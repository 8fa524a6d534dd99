// Hierarchical global bundling of an RGB-D sequence, offline (BundleFusion,
// Dai et al., TOG 2017, sec. 4 and 5):
//
//  1. Frames stream from the reader in chunks of chunk_size frames sharing
//     chunk_overlap frames; each frame becomes a Frame (keypoints,
//     descriptors, dense cache; the full images are dropped). Within a chunk
//     every pair is matched and filtered (MatchFramePairs over ChunkPairs);
//     initial poses are chained from the Kabsch estimates of the pairs
//     (nearest earlier accepted frame); a frame with depth but no keypoint
//     match is aligned by ICP to the nearest earlier placed frame
//     (bundling.icp_fallback) and tied to it by virtual correspondences and
//     a dense pair; with frames.depth_timing.compensate the chained poses
//     give the camera motion around each frame, and its keypoints' points
//     and dense cache are moved from the depth image's time to the colour
//     image's (frames/depth_timing.h); the chunk is solved (sparse + dense
//     depth, weight schedule per GN step); after each solve the pair with the
//     largest max residual above local.max_residual loses its
//     correspondences and the solve repeats; a solve without a usable
//     solution (SolverSummary::IsSolutionUsable: non-finite cost, linear
//     solver failure) ends it and the chunk keeps the chained Kabsch poses
//     (solution "kabsch"). The optimised chunk is verified
//     (dense check of every frame against its nearest valid earlier frame,
//     ICP from the optimised relative pose with bundling.icp_verify,
//     connectivity); when it fails the Kabsch-chained solution is tried, and
//     frames failing both are marked invalid (never silently wrong poses).
//  2. The chunk's keyframe is its first valid frame; it carries the chunk's
//     keypoints transformed into its camera, duplicates (tracks linked by
//     accepted correspondences) merged into one averaged point.
//  3. Every keyframe is matched and filtered against all previous keyframes
//     (loop closure), or with bundling.global_max_candidates against the
//     nearest of them by the pose predicted from the chunk chain. Initial
//     keyframe poses chain the chunk-local relative poses (the next keyframe is
//     the current chunk's last frame) or, when that frame is invalid, the best
//     global match. The global solve over the keyframes is sparse, then the
//     worst pair above global.max_residual loses its correspondences and it
//     repeats until none is (or until a solve fails: LevelSummary::message
//     says which); a final solve adds dense terms between matched
//     keyframes.
//  4. Every frame's pose = its keyframe's global pose x its chunk-local pose.
//  5. Refinement over all frames: every accepted sparse correspondence (local
//     and global) plus dense terms between overlapping frames (view angle,
//     dense verification); rejected when it moves a frame more than
//     refine.max_pose_change.
//  6. Frames without usable depth or features, or that could not be placed,
//     are valid = false with a reason; the run goes on.
//
// Determinism: ParallelFor over frames and pairs with results in fixed slots,
// and the deterministic evaluator of the solvers: the same input gives the
// same poses for any thread count.
#ifndef LIBBUNDLE_BUNDLING_BUNDLER_H_
#define LIBBUNDLE_BUNDLING_BUNDLER_H_

#include <map>
#include <string>
#include <vector>

#include "libbundle/bundling/bundling_options.h"
#include "libbundle/correspondences/correspondence_filter.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/status.h"
#include "solvers/bundle_problem.h"
#include "solvers/solver_summary.h"

namespace bundle {

// Correspondences surviving each filter stage, summed over pairs, and the
// number of pairs rejected at each stage (FilterStageName keys).
struct CorrespondenceStats {
  int num_pairs = 0;
  int num_accepted = 0;
  FilterCounts counts;
  std::map<std::string, int> rejected_at;
  // Pairs accepted by the filters whose correspondences a solve removed.
  int num_removed_by_residual = 0;

  void Add(const PairCorrespondences& pair);
};

struct ChunkSummary {
  int index = 0;
  int first_frame = 0;  // sequence indices, inclusive
  int last_frame = 0;
  int keyframe = -1;         // sequence index of the keyframe; -1 if none
  int num_valid_frames = 0;  // frames with a local pose
  int num_keyframe_features = 0;
  CorrespondenceStats correspondences;
  // "optimised" (the local solve's poses), "kabsch" (the chained Kabsch
  // poses: the local solve gave no usable solution, see `solves`, or had
  // nothing to solve with one frame placed, or the optimised poses failed
  // chunk verification for more frames) or "failed" (no valid frame).
  std::string solution;
  // Why frames were dropped or the fallback taken (for a failed local solve
  // the solve's number, solver, termination and message).
  std::string message;
  // Frames placed by the ICP fallback (no keypoint match).
  int num_icp_fallback = 0;
  std::vector<SolverSummary> solves;
  double max_residual = 0.0;  // metres, over the remaining pairs
};

struct LevelSummary {
  CorrespondenceStats correspondences;
  std::vector<SolverSummary> solves;
  int num_poses = 0;
  int num_sparse = 0;
  int num_dense_pairs = 0;
  double max_residual = 0.0;  // metres, final
  bool applied = true;        // refinement: false when rejected
  // Refinement: the largest pose change or why it was rejected; global: which
  // solve failed, empty when none did.
  std::string message;
};

struct FrameResult {
  int index = 0;
  double timestamp = 0.0;
  bool valid = false;
  std::string reason;  // why invalid
  Pose3d world_from_cam;
  int chunk = -1;
  int num_keypoints = 0;
};

struct BundlingTimes {
  double features_s = 0.0;  // reading + preprocessing + extraction
  double local_matching_s = 0.0;
  double local_solve_s = 0.0;
  // Depth/colour time offset compensation of the chunk frames (part of
  // local_solve_s).
  double depth_timing_s = 0.0;
  double global_matching_s = 0.0;
  double global_solve_s = 0.0;
  double refine_s = 0.0;
  double total_s = 0.0;
};

struct BundlingResult {
  std::vector<FrameResult> frames;  // one per processed input frame
  std::vector<ChunkSummary> chunks;
  LevelSummary global;
  LevelSummary refine;
  BundlingTimes times;
  // The global problem over the keyframes as last solved (poses optimised).
  BundleProblem global_problem;
  // Its poses before the first global solve (the chained keyframe poses), and
  // the sequence frame index of each of its poses: `bundlekit compare`
  // re-solves it from this start and evaluates the keyframes against GT.
  std::vector<Pose3d> global_initial_poses;
  std::vector<int> global_problem_frames;
  int num_invalid_frames = 0;
};

struct BundlingRunOptions {
  // Frames of the reader to use (from the start); <= 0 = all.
  int max_frames = 0;
  // Progress lines on stderr (only on a TTY; see util/progress.h).
  bool show_progress = true;
};

// Runs the whole hierarchy. InvalidArgument for invalid options, DataError
// for an empty sequence; per-frame problems are reported in the result.
StatusOr<BundlingResult> RunBundling(const SequenceReader& reader,
                                     const BundlingOptions& options,
                                     const BundlingRunOptions& run = {});

// Largest |world_from_cam_i * p_i - world_from_cam_j * p_j| over the sparse
// correspondences of each (frame_i, frame_j) pair, metres.
std::map<std::pair<int, int>, double> MaxPairResiduals(
    const BundleProblem& problem);

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_BUNDLER_H_
