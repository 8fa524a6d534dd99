// The global stage of the bundler (BundleFusion, Dai et al., TOG 2017, sec.
// 4.3), over the keyframes of the solved chunks:
//  1. every keyframe is matched and filtered against all previous
//     keyframes (loop closure), or with bundling.global_max_candidates
//     against the nearest of them by the pose predicted from the chunk
//     chain (GlobalCandidates);
//  2. initial keyframe poses chain the chunk-local relative poses (the next
//     keyframe is a frame of the previous chunk) or, when that frame is
//     invalid, the best global match;
//  3. the global solve over the keyframes is sparse, then the worst pair
//     above global.max_residual loses its correspondences and it repeats
//     until none is (or until a solve fails: LevelSummary::message says
//     which); a final solve adds dense terms between matched keyframes.
#ifndef LIBBUNDLE_BUNDLING_GLOBAL_STAGE_H_
#define LIBBUNDLE_BUNDLING_GLOBAL_STAGE_H_

#include <optional>
#include <string>
#include <vector>

#include "libbundle/bundling/bundling_options.h"
#include "libbundle/bundling/bundling_summary.h"
#include "libbundle/bundling/chunk_stage.h"
#include "libbundle/bundling/problem/bundle_problem.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/util/status.h"

namespace bundle {

// The earlier keyframes a new keyframe is matched against: all of
// `matchable`, or with max_candidates > 0 and a predicted pose `prior` the
// max_candidates nearest by predicted pose (`priors`, per keyframe; camera
// distance in metres + view angle / angle_deg_per_metre degrees; `previous`
// always first, keyframes without a prediction last). Ascending indices.
std::vector<int> GlobalCandidates(
    const std::vector<int>& matchable,
    const std::vector<std::optional<Pose3d>>& priors,
    const std::optional<Pose3d>& prior, int previous, int max_candidates,
    double angle_deg_per_metre);

// Moves the keyframe out of every chunk with anchor >= 0, in chunk order
// (the global stage's keyframe list; ChunkResult::keyframe is left empty).
std::vector<Frame> TakeKeyframes(std::vector<ChunkResult>* chunks);

struct GlobalResult {
  LevelSummary summary;
  // Per keyframe: its chunk (index into the chunk results), sequence frame
  // index, whether it kept a global pose and why not.
  std::vector<int> keyframe_chunk;
  std::vector<int> keyframe_frame;
  std::vector<bool> keyframe_ok;
  std::vector<std::string> keyframe_why;
  // The problem over the keyframes as last solved (poses optimised);
  // keyframe_to_problem[kf] is its pose index, -1 if it is not in it.
  BundleProblem problem;
  std::vector<int> keyframe_to_problem;
  // The problem's poses before the first solve (the chained keyframe poses)
  // and the sequence frame index of each of its poses.
  std::vector<Pose3d> initial_poses;
  std::vector<int> problem_frames;
  // The accepted keyframe pairs (keyframe indices; raw matches dropped).
  std::vector<PairCorrespondences> pairs;
  double matching_s = 0.0;
  double solve_s = 0.0;
};

class GlobalStage {
 public:
  GlobalStage(const BundlingOptions& options, int num_threads)
      : options_(options), num_threads_(num_threads) {}

  // chunks: every chunk's result in order; keyframes: TakeKeyframes of
  // them. InvalidArgument for inconsistent keyframes (descriptor types).
  StatusOr<GlobalResult> Run(const std::vector<ChunkResult>& chunks,
                             const std::vector<Frame>& keyframes) const;

 private:
  // Step 1; fills result->pairs, keyframe_chunk, keyframe_frame and the
  // correspondence statistics.
  Status MatchKeyframes(const std::vector<ChunkResult>& chunks,
                        const std::vector<Frame>& keyframes,
                        GlobalResult* result) const;
  // Steps 2 and 3.
  void Solve(const std::vector<ChunkResult>& chunks,
             const std::vector<Frame>& keyframes, GlobalResult* result) const;

  const BundlingOptions& options_;
  int num_threads_;
};

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_GLOBAL_STAGE_H_
