#include "libbundle/bundling/bundler.h"

#include <algorithm>
#include <iterator>
#include <optional>
#include <utility>

#include "libbundle/bundling/chunk_stage.h"
#include "libbundle/bundling/frame_stage.h"
#include "libbundle/bundling/global_stage.h"
#include "libbundle/bundling/propagation.h"
#include "libbundle/bundling/refinement_stage.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/progress.h"
#include "libbundle/util/timer.h"

namespace bundle {
namespace {

// The frame and chunk stages over every chunk, in order: the frames shared
// with the previous chunk are carried over, not read again. Fills the frame
// results, chunk summaries and times of *result, and *dense with every
// frame's dense cache (from the first chunk that holds it).
StatusOr<std::vector<ChunkResult>> RunChunkStages(
    const SequenceReader& reader, const BundlingOptions& options, int threads,
    bool show_progress, BundlingResult* result,
    std::vector<DenseFrame>* dense) {
  const int num_frames = static_cast<int>(result->frames.size());
  const FrameStage frame_stage(reader, options);
  const ChunkStage chunk_stage(options, threads);
  Progress progress("bundling", num_frames, show_progress);
  std::vector<ChunkResult> chunks;
  std::vector<StageFrame> carry;  // overlap frames of the previous chunk
  for (const ChunkRange& range : PlanChunks(num_frames, options)) {
    const int start = range.first_frame, n = range.num_frames;
    Timer timer;
    const int num_carried = std::min<int>(carry.size(), n);
    std::vector<StageFrame> slots =
        frame_stage.RunRange(start + num_carried, n - num_carried, threads);
    slots.insert(slots.begin(), std::make_move_iterator(carry.begin()),
                 std::make_move_iterator(carry.begin() + num_carried));
    for (int k = num_carried; k < n; ++k) {
      FrameResult& fr = result->frames[start + k];
      fr.num_keypoints = static_cast<int>(slots[k].frame.keypoints.size());
      if (!slots[k].usable) fr.reason = slots[k].reason;
    }
    result->times.features_s += timer.ElapsedSeconds();

    StatusOr<ChunkResult> chunk =
        chunk_stage.Run(static_cast<int>(chunks.size()), start, &slots);
    if (!chunk.ok()) return chunk.status();
    result->times.local_matching_s += chunk->times.matching_s;
    result->times.local_solve_s += chunk->times.solve_s;
    result->times.depth_timing_s += chunk->times.depth_timing_s;
    for (int k = 0; k < n; ++k) {
      if (!chunk->reasons[k].empty()) {
        result->frames[start + k].reason = chunk->reasons[k];
      }
    }
    for (int k = 0; k < n; ++k) {
      if ((*dense)[start + k].NumPixels() == 0) {
        (*dense)[start + k] = std::move(slots[k].frame.dense);
      }
    }
    carry.clear();
    for (int k = std::max(0, n - options.chunk_overlap); k < n; ++k) {
      StageFrame copy;
      copy.usable = slots[k].usable;
      copy.reason = slots[k].reason;
      copy.has_depth = slots[k].has_depth;
      if (IsPlaceable(slots[k], options)) {
        copy.frame = std::move(slots[k].frame);
        copy.frame.dense = (*dense)[start + k];
      }
      carry.push_back(std::move(copy));
    }
    progress.Advance(n - num_carried);
    result->chunks.push_back(chunk->summary);
    chunks.push_back(std::move(*chunk));
  }
  progress.Finish();
  return chunks;
}

// Frame results from the final poses; counts the invalid frames.
void FinishFrames(const std::vector<std::optional<Pose3d>>& poses,
                  BundlingResult* result) {
  for (size_t f = 0; f < poses.size(); ++f) {
    FrameResult& fr = result->frames[f];
    fr.valid = poses[f].has_value();
    if (fr.valid) {
      fr.world_from_cam = *poses[f];
      fr.reason.clear();
    } else {
      fr.chunk = -1;
      if (fr.reason.empty()) fr.reason = "could not be placed";
      ++result->num_invalid_frames;
    }
  }
}

}  // namespace

StatusOr<BundlingResult> RunBundling(const SequenceReader& reader,
                                     const BundlingOptions& options,
                                     const BundlingRunOptions& run) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  int num_frames = reader.NumFrames();
  if (run.max_frames > 0) num_frames = std::min(num_frames, run.max_frames);
  if (num_frames <= 0) return DataError("the sequence has no frames");
  const int threads = ResolveNumThreads(options.num_threads);
  Timer total_timer;

  BundlingResult result;
  result.frames.resize(num_frames);
  for (int i = 0; i < num_frames; ++i) {
    result.frames[i].index = i;
    result.frames[i].timestamp = reader.Frame(i).timestamp;
  }
  std::vector<DenseFrame> dense(num_frames);
  StatusOr<std::vector<ChunkResult>> chunks = RunChunkStages(
      reader, options, threads, run.show_progress, &result, &dense);
  if (!chunks.ok()) return chunks.status();

  std::vector<Frame> keyframes = TakeKeyframes(&*chunks);
  StatusOr<GlobalResult> global =
      GlobalStage(options, threads).Run(*chunks, keyframes);
  if (!global.ok()) return global.status();
  keyframes.clear();
  result.global = global->summary;
  result.times.global_matching_s = global->matching_s;
  result.times.global_solve_s = global->solve_s;

  std::vector<std::optional<Pose3d>> poses =
      PropagatePoses(*chunks, *global, &result.frames);
  Timer refine_timer;
  result.refine =
      RefinementStage(options, threads).Run(*chunks, *global, &dense, &poses);
  result.times.refine_s = refine_timer.ElapsedSeconds();

  FinishFrames(poses, &result);
  result.global_problem = std::move(global->problem);
  result.global_initial_poses = std::move(global->initial_poses);
  result.global_problem_frames = std::move(global->problem_frames);
  result.times.total_s = total_timer.ElapsedSeconds();
  return result;
}

}  // namespace bundle
