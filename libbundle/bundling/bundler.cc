#include "libbundle/bundling/bundler.h"

#include <algorithm>
#include <iterator>
#include <map>
#include <optional>
#include <utility>

#include "libbundle/bundling/depth_offset.h"
#include "libbundle/bundling/frame_stage.h"
#include "libbundle/bundling/global_stage.h"
#include "libbundle/bundling/propagation.h"
#include "libbundle/bundling/refinement_stage.h"
#include "libbundle/util/interrupt.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/progress.h"
#include "libbundle/util/timer.h"

namespace bundle {
namespace {

// InvalidArgument unless `chunks` are the chunks of `plan`, in order.
Status CheckChunksMatchPlan(const std::vector<ChunkResult>& chunks,
                            const std::vector<ChunkRange>& plan) {
  if (chunks.size() != plan.size()) {
    return InvalidArgument("the sequence has " + std::to_string(plan.size()) +
                           " chunks, " + std::to_string(chunks.size()) +
                           " chunk results given");
  }
  for (size_t c = 0; c < plan.size(); ++c) {
    const ChunkResult& chunk = chunks[c];
    if (chunk.summary.index != static_cast<int>(c) ||
        chunk.first_frame != plan[c].first_frame ||
        chunk.num_frames != plan[c].num_frames) {
      return InvalidArgument("chunk result " + std::to_string(c) + " (index " +
                             std::to_string(chunk.summary.index) + ", frames " +
                             std::to_string(chunk.first_frame) + " + " +
                             std::to_string(chunk.num_frames) +
                             ") is not chunk " + std::to_string(c) +
                             " of the plan (frames " +
                             std::to_string(plan[c].first_frame) + " + " +
                             std::to_string(plan[c].num_frames) + ")");
    }
  }
  return Status::Ok();
}

// Frame results and times of the chunk stages, every frame's dense cache
// (from the chunk that owns it).
void CollectChunks(std::vector<ChunkResult>* chunks, BundlingResult* result,
                   std::vector<DenseFrame>* dense) {
  for (ChunkResult& chunk : *chunks) {
    for (int k = chunk.first_owned; k < chunk.num_frames; ++k) {
      FrameResult& fr = result->frames[chunk.first_frame + k];
      fr.num_keypoints = chunk.num_keypoints[k];
      fr.reason = chunk.frame_reasons[k];
      (*dense)[chunk.first_frame + k] =
          std::move(chunk.dense[k - chunk.first_owned]);
    }
    chunk.dense.clear();
    for (int k = 0; k < chunk.num_frames; ++k) {
      if (!chunk.reasons[k].empty()) {
        result->frames[chunk.first_frame + k].reason = chunk.reasons[k];
      }
    }
    result->times.features_s += chunk.times.frames_s;
    result->times.local_matching_s += chunk.times.matching_s;
    result->times.local_chain_solve_verify_s +=
        chunk.times.chain_solve_verify_s;
    result->times.depth_timing_s += chunk.times.depth_timing_s;
    result->chunks.push_back(chunk.summary);
  }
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

// What the depth-offset pilot computed of its chunks, by chunk index.
using PilotChunks = std::map<int, PilotChunk>;

// RunChunkStages with the depth-offset correction already in `options`;
// the chunks of *pilot (may be null) take their frames and matches from
// there (times.frames_s and matching_s then ~0: the pilot's time is
// DepthOffsetEstimate::seconds).
StatusOr<std::vector<ChunkResult>> RunChunkStagesCorrected(
    const SequenceReader& reader, const BundlingOptions& options,
    int num_frames, int first_chunk, int end_chunk,
    const BundlingRunOptions& run, PilotChunks* pilot);

// BundleChunks with the depth-offset correction already in `options`.
StatusOr<BundlingResult> BundleChunksCorrected(
    const SequenceReader& reader, const BundlingOptions& options,
    const DepthOffsetEstimate& estimate, int num_frames,
    std::vector<ChunkResult> chunks);

// The pilot of depth_offset.h: `options` with its correction, what it
// found and what it computed of its chunks.
struct CorrectedOptions {
  BundlingOptions options;
  DepthOffsetEstimate estimate;
  PilotChunks pilot;
};
StatusOr<CorrectedOptions> CorrectDepthOffset(const SequenceReader& reader,
                                              const BundlingOptions& options,
                                              int num_frames) {
  CorrectedOptions corrected;
  StatusOr<DepthOffsetEstimate> estimate = EstimateDepthOffset(
      reader, options, num_frames, ResolveNumThreads(options.num_threads),
      &corrected.pilot);
  if (!estimate.ok()) return estimate.status();
  corrected.options = WithDepthOffset(options, *estimate);
  corrected.estimate = std::move(*estimate);
  return corrected;
}

}  // namespace

StatusOr<int> NumBundlingFrames(const SequenceReader& reader,
                                const BundlingRunOptions& run) {
  int num_frames = reader.NumFrames();
  if (run.max_frames > 0) num_frames = std::min(num_frames, run.max_frames);
  if (num_frames <= 0) return DataError("the sequence has no frames");
  return num_frames;
}

StatusOr<std::vector<ChunkResult>> RunChunkStages(
    const SequenceReader& reader, const BundlingOptions& options,
    int num_frames, int first_chunk, int end_chunk,
    const BundlingRunOptions& run) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  auto corrected = CorrectDepthOffset(reader, options, num_frames);
  if (!corrected.ok()) return corrected.status();
  return RunChunkStagesCorrected(reader, corrected->options, num_frames,
                                 first_chunk, end_chunk, run,
                                 &corrected->pilot);
}

namespace {

StatusOr<std::vector<ChunkResult>> RunChunkStagesCorrected(
    const SequenceReader& reader, const BundlingOptions& options,
    int num_frames, int first_chunk, int end_chunk,
    const BundlingRunOptions& run, PilotChunks* pilot) {
  const std::vector<ChunkRange> plan = PlanChunks(num_frames, options);
  const int num_chunks = static_cast<int>(plan.size());
  if (first_chunk < 0 || end_chunk > num_chunks || first_chunk >= end_chunk) {
    return InvalidArgument(
        "chunks " + std::to_string(first_chunk) + ":" +
        std::to_string(end_chunk) + " are not a range of " +
        "the sequence's chunks 0:" + std::to_string(num_chunks));
  }
  const int threads = ResolveNumThreads(options.num_threads);
  const FrameStage frame_stage(reader, options);
  const ChunkStage chunk_stage(options, threads);
  Progress progress("bundling",
                    plan[end_chunk - 1].first_frame +
                        plan[end_chunk - 1].num_frames -
                        plan[first_chunk].first_frame,
                    run.show_progress);
  std::vector<ChunkResult> chunks;
  std::vector<StageFrame> carry;  // frames shared with the previous chunk
  for (int c = first_chunk; c < end_chunk; ++c) {
    BUNDLE_RETURN_IF_ERROR(
        CheckInterrupt("before chunk " + std::to_string(c) + " of bundling"));
    const int start = plan[c].first_frame, n = plan[c].num_frames;
    Timer timer;
    const int num_carried = std::min<int>(carry.size(), n);
    std::vector<StageFrame> frames;
    std::optional<std::vector<PairCorrespondences>> matched;
    auto read = pilot != nullptr ? pilot->find(c) : PilotChunks::iterator();
    if (pilot != nullptr && read != pilot->end()) {
      frames = std::move(read->second.frames);
      matched = std::move(read->second.matched);
      pilot->erase(read);
    } else {
      frames =
          frame_stage.RunRange(start + num_carried, n - num_carried, threads);
      frames.insert(frames.begin(), std::make_move_iterator(carry.begin()),
                    std::make_move_iterator(carry.begin() + num_carried));
    }
    const double frames_s = timer.ElapsedSeconds();
    carry.assign(frames.end() - std::min(options.chunk_overlap, n),
                 frames.end());
    StatusOr<ChunkResult> chunk =
        chunk_stage.Run(c, start, &frames, matched ? &*matched : nullptr);
    if (!chunk.ok()) return chunk.status();
    chunk->times.frames_s = frames_s;
    chunks.push_back(std::move(*chunk));
    progress.Advance(n - num_carried);
  }
  progress.Finish();
  return chunks;
}

}  // namespace

StatusOr<BundlingResult> BundleChunks(const SequenceReader& reader,
                                      const BundlingOptions& options,
                                      int num_frames,
                                      std::vector<ChunkResult> chunks) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  BUNDLE_RETURN_IF_ERROR(
      CheckChunksMatchPlan(chunks, PlanChunks(num_frames, options)));
  auto corrected = CorrectDepthOffset(reader, options, num_frames);
  if (!corrected.ok()) return corrected.status();
  return BundleChunksCorrected(reader, corrected->options, corrected->estimate,
                               num_frames, std::move(chunks));
}

namespace {

StatusOr<BundlingResult> BundleChunksCorrected(
    const SequenceReader& reader, const BundlingOptions& options,
    const DepthOffsetEstimate& estimate, int num_frames,
    std::vector<ChunkResult> chunks) {
  BUNDLE_RETURN_IF_ERROR(
      CheckChunksMatchPlan(chunks, PlanChunks(num_frames, options)));
  const int threads = ResolveNumThreads(options.num_threads);
  Timer total_timer;
  BundlingResult result;
  result.depth_timing = estimate;
  result.frames.resize(num_frames);
  for (int i = 0; i < num_frames; ++i) {
    result.frames[i].index = i;
    result.frames[i].timestamp = reader.Frame(i).timestamp;
  }
  std::vector<DenseFrame> dense(num_frames);
  CollectChunks(&chunks, &result, &dense);

  BUNDLE_RETURN_IF_ERROR(CheckInterrupt("before the global stage"));
  std::vector<Frame> keyframes = TakeKeyframes(&chunks);
  StatusOr<GlobalResult> global =
      GlobalStage(options, threads).Run(chunks, keyframes);
  if (!global.ok()) return global.status();
  keyframes.clear();
  result.global = global->summary;
  result.times.global_matching_s = global->matching_s;
  result.times.global_solve_s = global->solve_s;

  BUNDLE_RETURN_IF_ERROR(CheckInterrupt("before the refinement"));
  std::vector<std::optional<Pose3d>> poses =
      PropagatePoses(chunks, *global, &result.frames);
  Timer refine_timer;
  result.refine = RefinementStage(options, threads, &reader)
                      .Run(chunks, *global, &dense, &poses);
  result.times.refine_s = refine_timer.ElapsedSeconds();

  FinishFrames(poses, &result);
  result.global_problem = std::move(global->problem);
  result.global_initial_poses = std::move(global->initial_poses);
  result.global_problem_frames = std::move(global->problem_frames);
  result.times.total_s = total_timer.ElapsedSeconds();
  return result;
}

}  // namespace

StatusOr<BundlingResult> RunBundling(const SequenceReader& reader,
                                     const BundlingOptions& options,
                                     const BundlingRunOptions& run) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  StatusOr<int> num_frames = NumBundlingFrames(reader, run);
  if (!num_frames.ok()) return num_frames.status();
  Timer timer;
  auto corrected = CorrectDepthOffset(reader, options, *num_frames);
  if (!corrected.ok()) return corrected.status();
  const BundlingOptions& corrected_options = corrected->options;
  const int num_chunks =
      static_cast<int>(PlanChunks(*num_frames, corrected_options).size());
  StatusOr<std::vector<ChunkResult>> chunks =
      RunChunkStagesCorrected(reader, corrected_options, *num_frames, 0,
                              num_chunks, run, &corrected->pilot);
  if (!chunks.ok()) return chunks.status();
  const double chunk_s = timer.ElapsedSeconds();
  StatusOr<BundlingResult> result =
      BundleChunksCorrected(reader, corrected_options, corrected->estimate,
                            *num_frames, std::move(*chunks));
  if (result.ok()) result->times.total_s += chunk_s;
  return result;
}

}  // namespace bundle
