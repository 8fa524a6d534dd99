// Hierarchical global bundling of an RGB-D sequence, offline (BundleFusion,
// Dai et al., TOG 2017, sec. 4 and 5): a short driver over the stages, each a
// type with its own header, options section and tests:
//
//   depth-offset pilot (depth_offset.h): with frames.depth_timing
//     .estimate_offset, a few chunks matched and chained to estimate the
//     stamps' depth/colour offset error; every later stage (and the fusion,
//     from BundlingResult::depth_timing) uses the correction it applied;
//   FrameStage (frame_stage.h): read, preprocess, keypoints, dense cache;
//     frames stream in chunks of chunk_size frames sharing chunk_overlap
//     frames, the full images are dropped;
//   ChunkStage (chunk_stage.h): intra-chunk matching, initial chain (ICP
//     fallback), depth-time compensation, local solve with outlier removal,
//     verification, keyframe merge -> ChunkResult;
//   GlobalStage (global_stage.h): keyframe matching over predicted-pose
//     candidates, global solve with outlier removal, dense final solve;
//   PropagatePoses (propagation.h): every frame's pose = its keyframe's
//     global pose x its chunk-local pose;
//   RefinementStage (refinement_stage.h): all frames, every accepted sparse
//     correspondence plus dense terms between overlapping frames.
// Frames without usable depth or features, or that could not be placed, are
// valid = false with a reason; the run goes on.
//
// Determinism: ParallelFor over frames and pairs with results in fixed slots,
// and the deterministic evaluator of the solvers: the same input gives the
// same poses for any thread count.
#ifndef LIBBUNDLE_BUNDLING_BUNDLER_H_
#define LIBBUNDLE_BUNDLING_BUNDLER_H_

#include <vector>

#include "libbundle/bundling/bundling_options.h"
#include "libbundle/bundling/bundling_summary.h"
#include "libbundle/bundling/chunk_stage.h"
#include "libbundle/bundling/problem/bundle_problem.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/status.h"

namespace bundle {

struct BundlingResult {
  std::vector<FrameResult> frames;  // one per processed input frame
  std::vector<ChunkSummary> chunks;
  LevelSummary global;
  LevelSummary refine;
  BundlingTimes times;
  DepthOffsetEstimate depth_timing;  // frames.depth_timing.estimate_offset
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

// Runs the whole hierarchy: RunChunkStages over every chunk, then
// BundleChunks. InvalidArgument for invalid options, DataError for an empty
// sequence, Cancelled after SIGINT/SIGTERM (util/interrupt.h; checked
// before each chunk and each later stage); per-frame problems are reported
// in the result.
StatusOr<BundlingResult> RunBundling(const SequenceReader& reader,
                                     const BundlingOptions& options,
                                     const BundlingRunOptions& run = {});

// The frames RunBundling uses of `reader` (run.max_frames), or DataError for
// none.
StatusOr<int> NumBundlingFrames(const SequenceReader& reader,
                                const BundlingRunOptions& run);

// The frame and chunk stages for chunks [first_chunk, end_chunk) of
// PlanChunks(num_frames, options), in order; frames shared by consecutive
// chunks are read once and each chunk gets them as the frame stage gave them,
// so the result of a chunk is the same whichever range it is run in (the
// shards of `reconstruct --chunks`). InvalidArgument for invalid options or
// a range outside the plan.
StatusOr<std::vector<ChunkResult>> RunChunkStages(
    const SequenceReader& reader, const BundlingOptions& options,
    int num_frames, int first_chunk, int end_chunk,
    const BundlingRunOptions& run = {});

// RunChunkStages and BundleChunks each run the same deterministic
// depth-offset pilot, so the shards of a sharded run and their merge agree
// on the correction without passing it.
//
// The rest of the hierarchy over the results of every chunk of
// PlanChunks(num_frames, options) (in order, e.g. read back from shards):
// global stage, propagation, refinement. InvalidArgument when the chunks do
// not match the plan.
StatusOr<BundlingResult> BundleChunks(const SequenceReader& reader,
                                      const BundlingOptions& options,
                                      int num_frames,
                                      std::vector<ChunkResult> chunks);

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_BUNDLER_H_
