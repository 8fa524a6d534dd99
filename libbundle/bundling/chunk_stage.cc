#include "libbundle/bundling/chunk_stage.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "libbundle/bundling/depth_offset.h"
#include "libbundle/bundling/internal/frame_links.h"
#include "libbundle/bundling/keyframe_merge.h"
#include "libbundle/bundling/level_solve.h"
#include "libbundle/correspondences/front_end.h"
#include "libbundle/frames/depth_timing.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"

namespace bundle {

std::vector<ChunkRange> PlanChunks(int num_frames,
                                   const BundlingOptions& options) {
  std::vector<ChunkRange> chunks;
  if (num_frames <= 0) return chunks;
  const int stride = options.chunk_size - options.chunk_overlap;
  for (int start = 0; start == 0 || start + options.chunk_overlap < num_frames;
       start += stride) {
    chunks.push_back({start, std::min(options.chunk_size, num_frames - start)});
  }
  return chunks;
}

bool IsPlaceable(const StageFrame& frame, const BundlingOptions& options) {
  return frame.usable || (options.icp_fallback && frame.has_depth);
}

namespace {

using internal::AlignByIcp;
using internal::DenseGridPoints;
using internal::IcpFrameOf;
using internal::VerifyRelativePose;

// A chunk pair tied by ICP instead of keypoints (chunk-local indices).
struct IcpLink {
  int frame_i = 0;
  int frame_j = 0;
  Pose3d cam_i_from_cam_j;
};

// One run of the chunk stage: the steps of chunk_stage.h as methods over
// the state they share.
class ChunkRun {
 public:
  ChunkRun(const BundlingOptions& options, int num_threads, int index,
           int first_frame, std::vector<StageFrame>* slots)
      : options_(options),
        threads_(num_threads),
        start_(first_frame),
        n_(static_cast<int>(slots->size())),
        slots_(*slots),
        placeable_(n_),
        frames_(n_),
        icp_frames_(n_),
        icp_errors_(n_),
        chained_(n_),
        why_(n_) {
    ChunkSummary& summary = result_.summary;
    summary.index = index;
    summary.first_frame = first_frame;
    summary.last_frame = first_frame + n_ - 1;
    result_.first_frame = first_frame;
    result_.num_frames = n_;
    result_.first_owned = index == 0 ? 0 : std::min(options.chunk_overlap, n_);
    for (int k = 0; k < n_; ++k) {
      placeable_[k] = IsPlaceable(slots_[k], options_);
      if (placeable_[k]) frames_[k] = slots_[k].frame;
      result_.num_keypoints.push_back(
          static_cast<int>(slots_[k].frame.keypoints.size()));
      result_.frame_reasons.push_back(slots_[k].usable ? std::string()
                                                       : slots_[k].reason);
    }
  }

  StatusOr<ChunkResult> Run(std::vector<PairCorrespondences>* matched) {
    Timer timer;
    if (Status s = Match(matched); !s.ok()) return s;
    result_.times.matching_s = timer.ElapsedSeconds();
    timer.Restart();
    Chain();
    CompensateDepthTime();
    SolveLocal();
    Select();
    MakeKeyframe();
    for (int k = result_.first_owned; k < n_; ++k) {
      result_.dense.push_back(std::move(slots_[k].frame.dense));
    }
    result_.times.chain_solve_verify_s = timer.ElapsedSeconds();
    return std::move(result_);
  }

  // Steps 1-2, then the cost of each correction (depth_offset.h); *matched
  // (may be null) gets step 1's matches.
  StatusOr<std::vector<double>> OffsetCosts(
      const std::vector<double>& corrections,
      std::vector<PairCorrespondences>* matched) {
    if (Status s = Match(nullptr); !s.ok()) return s;
    Chain();
    std::vector<const PairCorrespondences*> pairs;
    for (const auto& entry : accepted_) pairs.push_back(entry.second);
    std::vector<double> costs = DepthOffsetCosts(
        frames_, chained_, pairs, options_.front_end.frames.depth_timing,
        corrections, threads_);
    accepted_.clear();
    if (matched != nullptr) *matched = std::move(matched_);
    return costs;
  }

 private:
  // Step 1, or its result `given` (consumed) when not null.
  Status Match(std::vector<PairCorrespondences>* given);
  void Chain();
  void CompensateDepthTime();
  void SolveLocal();
  // Frames of `poses` that fail verification against their nearest valid
  // earlier frame, with the reasons in *reasons.
  std::vector<int> VerificationFailures(
      const std::vector<std::optional<Pose3d>>& poses,
      std::vector<std::string>* reasons);
  void Select();
  void MakeKeyframe();

  // The ICP pyramid of frame k's dense cache, built on first use; null
  // (with icp_errors_[k]) when it cannot be built.
  const IcpFrame* IcpFrameAt(int k);
  // ICP of chunk frame k onto frame i from *i_from_k.
  bool Align(int k, int i, Pose3d* i_from_k, std::string* why);

  const BundlingOptions& options_;
  const int threads_;
  const int start_;
  const int n_;
  std::vector<StageFrame>& slots_;
  std::vector<bool> placeable_;
  std::vector<Frame> frames_;  // placeable frames (matching, solving)
  std::vector<std::optional<IcpFrame>> icp_frames_;
  std::vector<std::string> icp_errors_;
  std::vector<PairCorrespondences> matched_;
  std::map<PairKey, const PairCorrespondences*> accepted_;
  std::vector<std::optional<Pose3d>> chained_;
  std::vector<std::optional<Pose3d>> solved_;
  int anchor_ = -1;
  std::vector<std::string> why_;
  std::vector<IcpLink> icp_links_;
  std::set<PairKey> removed_local_;
  // Why the chunk keeps its chained Kabsch poses instead of optimised ones
  // (the local solve failed or there was nothing to solve); empty: solved.
  std::string not_optimised_;
  ChunkResult result_;
};

const IcpFrame* ChunkRun::IcpFrameAt(int k) {
  if (!icp_frames_[k] && icp_errors_[k].empty()) {
    StatusOr<IcpFrame> built = IcpFrameOf(frames_[k].dense, options_);
    if (built.ok()) {
      icp_frames_[k] = std::move(*built);
    } else {
      icp_errors_[k] = built.status().message();
    }
  }
  return icp_frames_[k] ? &*icp_frames_[k] : nullptr;
}

bool ChunkRun::Align(int k, int i, Pose3d* i_from_k, std::string* why) {
  const IcpFrame* source = IcpFrameAt(k);
  const IcpFrame* target = IcpFrameAt(i);
  if (source == nullptr || target == nullptr) {
    *why = "no ICP pyramid: " + icp_errors_[source == nullptr ? k : i];
    return false;
  }
  return AlignByIcp(*source, *target, options_, i_from_k, why);
}

Status ChunkRun::Match(std::vector<PairCorrespondences>* given) {
  if (given != nullptr) {
    matched_ = std::move(*given);
  } else {
    std::vector<FramePair> pairs;
    for (const FramePair& p : ChunkPairs(0, n_ - 1)) {
      if (slots_[p.first].usable && slots_[p.second].usable) {
        pairs.push_back(p);
      }
    }
    StatusOr<std::vector<PairCorrespondences>> matched =
        MatchFramePairs(frames_, pairs, options_.front_end, threads_);
    if (!matched.ok()) return matched.status();
    matched_ = std::move(*matched);
    // The filters name frames by Frame::id; use chunk-local indices.
    for (size_t q = 0; q < pairs.size(); ++q) {
      matched_[q].frame_i = pairs[q].first;
      matched_[q].frame_j = pairs[q].second;
    }
  }
  for (const PairCorrespondences& p : matched_) {
    result_.summary.correspondences.Add(p);
    if (p.accepted) accepted_[{p.frame_i, p.frame_j}] = &p;
  }
  return Status();
}

void ChunkRun::Chain() {
  for (int k = 0; k < n_; ++k) {
    if (!placeable_[k]) continue;
    if (anchor_ < 0) {
      anchor_ = k;
      chained_[k] = Pose3d::Identity();
      continue;
    }
    for (int i = k - 1; i >= 0; --i) {
      auto it = accepted_.find({i, k});
      if (chained_[i] && it != accepted_.end()) {
        chained_[k] = *chained_[i] * it->second->cam_i_from_cam_j;
        break;
      }
    }
    if (chained_[k]) continue;
    why_[k] = slots_[k].usable ? "no accepted match to an earlier chunk frame"
                               : slots_[k].reason;
    if (!options_.icp_fallback) continue;
    int i = k - 1;
    while (i >= 0 && !chained_[i]) --i;
    Pose3d i_from_k = Pose3d::Identity();
    std::string icp_why;
    if (Align(k, i, &i_from_k, &icp_why) &&
        VerifyRelativePose(frames_[k].dense, frames_[i].dense, i_from_k,
                           options_, &icp_why)) {
      chained_[k] = *chained_[i] * i_from_k;
      icp_links_.push_back({i, k, i_from_k});
      ++result_.summary.num_icp_fallback;
      why_[k].clear();
    } else {
      why_[k] += "; ICP fallback against frame " + std::to_string(start_ + i) +
                 " failed: " + icp_why;
    }
  }
}

// The chained poses give the camera motion around each frame; its
// keypoints' points and dense cache move to its colour time (depth_timing.h)
// and the correspondences are re-read from the moved keypoints.
void ChunkRun::CompensateDepthTime() {
  const DepthTimingOptions& timing = options_.front_end.frames.depth_timing;
  if (!timing.compensate) return;
  Timer timer;
  std::vector<const Frame*> timed(n_);
  for (int k = 0; k < n_; ++k) timed[k] = &frames_[k];
  const std::vector<std::optional<Pose3d>> color_from_depth =
      EstimateColorFromDepth(timed, chained_, timing);
  ParallelFor(0, n_, threads_, [&](int64_t k) {
    if (!color_from_depth[k]) return;
    bundle::CompensateDepthTime(*color_from_depth[k], timing, &frames_[k]);
    slots_[k].frame.keypoints = frames_[k].keypoints;
    slots_[k].frame.dense = frames_[k].dense;
    slots_[k].frame.depth_timestamp = frames_[k].depth_timestamp;
    icp_frames_[k].reset();
    icp_errors_[k].clear();
  });
  for (PairCorrespondences& p : matched_) {
    for (Correspondence& c : p.correspondences) {
      c.point_in_cam_i =
          frames_[p.frame_i].keypoints[c.keypoint_i].point_in_cam;
      c.point_in_cam_j =
          frames_[p.frame_j].keypoints[c.keypoint_j].point_in_cam;
    }
  }
  result_.times.depth_timing_s = timer.ElapsedSeconds();
}

void ChunkRun::SolveLocal() {
  solved_ = chained_;
  if (anchor_ < 0) return;
  ChunkSummary& summary = result_.summary;
  std::vector<int> to_problem(n_, -1), from_problem;
  std::vector<Pose3d> initial;
  for (int k = 0; k < n_; ++k) {
    if (!chained_[k]) continue;
    to_problem[k] = static_cast<int>(from_problem.size());
    from_problem.push_back(k);
    initial.push_back(*chained_[k]);
  }
  BundleProblem problem(initial);
  for (int k : from_problem) problem.dense_frames().push_back(frames_[k].dense);
  for (const auto& [key, pair] : accepted_) {
    const int pi = to_problem[key.first], pj = to_problem[key.second];
    if (pi < 0 || pj < 0) continue;
    for (const Correspondence& c : pair->correspondences) {
      SparseCorrespondence s;
      s.frame_i = pi;
      s.frame_j = pj;
      s.point_in_cam_i = c.point_in_cam_i;
      s.point_in_cam_j = c.point_in_cam_j;
      problem.sparse().push_back(s);
    }
    if (options_.local.dense) problem.dense_pairs().push_back({pi, pj});
  }
  for (const IcpLink& link : icp_links_) {
    const int pi = to_problem[link.frame_i], pj = to_problem[link.frame_j];
    for (const Vector3d& p : DenseGridPoints(frames_[link.frame_j].dense,
                                             options_.icp_correspondences)) {
      SparseCorrespondence s;
      s.frame_i = pi;
      s.frame_j = pj;
      s.point_in_cam_j = p;
      s.point_in_cam_i = link.cam_i_from_cam_j * p;
      problem.sparse().push_back(s);
    }
    if (options_.local.dense) problem.dense_pairs().push_back({pi, pj});
  }
  if (problem.NumPoses() > 1) {
    bool usable = true;
    const std::vector<PairKey> removed = SolveWithOutlierRemoval(
        options_.local, options_.local.dense, threads_, &problem,
        &summary.solves, &summary.max_residual, &usable);
    for (const PairKey& r : removed) {
      removed_local_.insert({from_problem[r.first], from_problem[r.second]});
    }
    summary.correspondences.num_removed_by_residual +=
        static_cast<int>(removed.size());
    if (!usable) {
      not_optimised_ = "local " + LastSolveFailure(summary.solves) +
                       "; using the chained Kabsch poses";
      // The residuals of the poses the chunk keeps.
      for (size_t q = 0; q < from_problem.size(); ++q) {
        problem.SetPose(static_cast<int>(q), *chained_[from_problem[q]]);
      }
      summary.max_residual = MaxResidual(problem);
    }
  } else {
    not_optimised_ = "no local solve: frame " +
                     std::to_string(start_ + anchor_) +
                     " is the only frame of the chunk placed";
  }
  const std::vector<bool> connected = ConnectedPoses(problem);
  for (size_t q = 0; q < from_problem.size(); ++q) {
    const int k = from_problem[q];
    if (connected[q]) {
      if (not_optimised_.empty())
        solved_[k] = problem.pose(static_cast<int>(q));
    } else {
      solved_[k].reset();
      chained_[k].reset();
      why_[k] =
          "disconnected from the chunk after removing pairs with residual > " +
          FormatDouble(options_.local.max_residual, 3) + " m";
    }
  }
  // Remaining local correspondences for the refinement.
  for (const SparseCorrespondence& s : problem.sparse()) {
    if (!connected[s.frame_i] || !connected[s.frame_j]) continue;
    SparseCorrespondence g = s;
    g.frame_i = start_ + from_problem[s.frame_i];
    g.frame_j = start_ + from_problem[s.frame_j];
    result_.sparse.push_back(g);
  }
}

std::vector<int> ChunkRun::VerificationFailures(
    const std::vector<std::optional<Pose3d>>& poses,
    std::vector<std::string>* reasons) {
  std::vector<int> failed;
  int previous = -1;
  for (int k = 0; k < n_; ++k) {
    if (!poses[k]) continue;
    if (previous >= 0) {
      std::string reason;
      const Pose3d prev_from_k = poses[previous]->Inverse() * *poses[k];
      bool ok = VerifyRelativePose(frames_[k].dense, frames_[previous].dense,
                                   prev_from_k, options_, &reason);
      if (ok && options_.icp_verify) {
        Pose3d icp_prev_from_k = prev_from_k;
        std::string icp_why;
        if (Align(k, previous, &icp_prev_from_k, &icp_why)) {
          const Pose3d delta = prev_from_k.Inverse() * icp_prev_from_k;
          const double moved = delta.translation().norm();
          const double turned = RotationAngle(delta) * 180.0 / M_PI;
          if (moved > options_.icp_verify_max_translation ||
              turned > options_.icp_verify_max_rotation_deg) {
            ok = false;
            reason =
                "ICP moves it by " + FormatDouble(moved, 3) + " m / " +
                FormatDouble(turned, 3) + " deg (limits " +
                FormatDouble(options_.icp_verify_max_translation, 3) + " m / " +
                FormatDouble(options_.icp_verify_max_rotation_deg, 3) + " deg)";
          }
        }
      }
      if (!ok) {
        failed.push_back(k);
        (*reasons)[k] = "chunk verification against frame " +
                        std::to_string(start_ + previous) +
                        " failed: " + reason;
      }
    }
    previous = k;
  }
  return failed;
}

// Verification of the optimised poses, falling back to the chained ones
// when they fail for fewer frames; sets the chunk's poses, solution,
// message and per-frame reasons.
void ChunkRun::Select() {
  ChunkSummary& summary = result_.summary;
  std::vector<std::string> solved_reasons(n_), chained_reasons(n_);
  const std::vector<int> solved_failed =
      VerificationFailures(solved_, &solved_reasons);
  std::vector<std::optional<Pose3d>> final_poses = solved_;
  summary.solution = not_optimised_.empty() ? "optimised" : "kabsch";
  summary.message = not_optimised_;
  if (!solved_failed.empty() && !not_optimised_.empty()) {
    // `solved_` are the chained poses already.
    summary.message += "; " + std::to_string(solved_failed.size()) +
                       " frame(s) failed chunk verification";
    for (int k : solved_failed) {
      final_poses[k].reset();
      why_[k] = solved_reasons[k];
    }
  } else if (!solved_failed.empty()) {
    const std::vector<int> chained_failed =
        VerificationFailures(chained_, &chained_reasons);
    if (chained_failed.size() < solved_failed.size()) {
      final_poses = chained_;
      summary.solution = "kabsch";
      summary.message = "optimised chunk failed verification for " +
                        std::to_string(solved_failed.size()) +
                        " frame(s); using the chained Kabsch poses";
      for (int k : chained_failed) {
        final_poses[k].reset();
        why_[k] = chained_reasons[k];
      }
    } else {
      summary.message = std::to_string(solved_failed.size()) +
                        " frame(s) failed chunk verification";
      for (int k : solved_failed) {
        final_poses[k].reset();
        why_[k] = solved_reasons[k];
      }
    }
  }
  if (anchor_ >= 0 && !final_poses[anchor_]) anchor_ = -1;
  if (anchor_ < 0) {
    summary.solution = "failed";
    if (summary.message.empty()) {
      summary.message = "no frame of the chunk could be placed";
    }
  }
  result_.anchor = anchor_;
  result_.reasons.assign(n_, std::string());
  for (int k = 0; k < n_; ++k) {
    if (final_poses[k]) ++summary.num_valid_frames;
    if (!final_poses[k] && placeable_[k]) result_.reasons[k] = why_[k];
  }
  // Drop local correspondences of frames that failed verification.
  std::vector<SparseCorrespondence>& sparse = result_.sparse;
  sparse.erase(std::remove_if(sparse.begin(), sparse.end(),
                              [&](const SparseCorrespondence& s) {
                                return !final_poses[s.frame_i - start_] ||
                                       !final_poses[s.frame_j - start_];
                              }),
               sparse.end());
  result_.anchor_from_cam = std::move(final_poses);
}

void ChunkRun::MakeKeyframe() {
  if (anchor_ < 0) return;
  result_.keyframe =
      MergeKeyframe(slots_, anchor_, result_.anchor_from_cam, matched_,
                    removed_local_, options_.keyframe_max_features);
  result_.summary.keyframe = start_ + anchor_;
  result_.summary.num_keyframe_features =
      static_cast<int>(result_.keyframe.keypoints.size());
}

}  // namespace

StatusOr<ChunkResult> ChunkStage::Run(
    int index, int first_frame, std::vector<StageFrame>* frames,
    std::vector<PairCorrespondences>* matched) const {
  return ChunkRun(options_, num_threads_, index, first_frame, frames)
      .Run(matched);
}

StatusOr<std::vector<double>> ChunkStage::OffsetCosts(
    int index, int first_frame, std::vector<StageFrame>* frames,
    const std::vector<double>& corrections,
    std::vector<PairCorrespondences>* matched) const {
  return ChunkRun(options_, num_threads_, index, first_frame, frames)
      .OffsetCosts(corrections, matched);
}

}  // namespace bundle
