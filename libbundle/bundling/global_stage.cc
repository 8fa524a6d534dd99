#include "libbundle/bundling/global_stage.h"

#include <algorithm>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "libbundle/bundling/internal/frame_links.h"
#include "libbundle/bundling/level_solve.h"
#include "libbundle/correspondences/front_end.h"
#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"

namespace bundle {

std::vector<int> GlobalCandidates(
    const std::vector<int>& matchable,
    const std::vector<std::optional<Pose3d>>& priors,
    const std::optional<Pose3d>& prior, int previous, int max_candidates,
    double angle_deg_per_metre) {
  if (max_candidates <= 0 || !prior ||
      static_cast<int>(matchable.size()) <= max_candidates) {
    return matchable;
  }
  std::vector<std::pair<double, int>> scored;
  for (const int e : matchable) {
    double score = std::numeric_limits<double>::infinity();
    if (e == previous) {
      score = -1.0;
    } else if (priors[e]) {
      score = (priors[e]->translation() - prior->translation()).norm() +
              internal::ViewAngleDeg(*priors[e], *prior) / angle_deg_per_metre;
    }
    scored.push_back({score, e});
  }
  std::stable_sort(
      scored.begin(), scored.end(),
      [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<int> chosen;
  for (int q = 0; q < max_candidates; ++q) chosen.push_back(scored[q].second);
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

std::vector<Frame> TakeKeyframes(std::vector<ChunkResult>* chunks) {
  std::vector<Frame> keyframes;
  for (ChunkResult& chunk : *chunks) {
    if (chunk.anchor >= 0) keyframes.push_back(std::move(chunk.keyframe));
    chunk.keyframe = Frame();
  }
  return keyframes;
}

StatusOr<GlobalResult> GlobalStage::Run(
    const std::vector<ChunkResult>& chunks,
    const std::vector<Frame>& keyframes) const {
  GlobalResult result;
  Timer timer;
  BUNDLE_RETURN_IF_ERROR(MatchKeyframes(chunks, keyframes, &result));
  result.matching_s = timer.ElapsedSeconds();
  timer.Restart();
  Solve(chunks, keyframes, &result);
  result.solve_s = timer.ElapsedSeconds();
  return result;
}

Status GlobalStage::MatchKeyframes(const std::vector<ChunkResult>& chunks,
                                   const std::vector<Frame>& keyframes,
                                   GlobalResult* result) const {
  std::vector<int> matchable_keyframes;  // with keypoints to match
  // Keyframe poses predicted from the chunk chain (for candidate selection).
  std::vector<std::optional<Pose3d>> keyframe_prior;
  for (size_t c = 0; c < chunks.size(); ++c) {
    const ChunkResult& chunk = chunks[c];
    if (chunk.anchor < 0) continue;
    const int kf = static_cast<int>(result->keyframe_chunk.size());
    if (kf >= static_cast<int>(keyframes.size())) {
      return InvalidArgument("chunk " + std::to_string(c) +
                             " has a keyframe beyond the " +
                             std::to_string(keyframes.size()) + " given");
    }
    const int frame = chunk.first_frame + chunk.anchor;
    result->keyframe_chunk.push_back(static_cast<int>(c));
    result->keyframe_frame.push_back(frame);
    // A keyframe without keypoints (a chunk placed by ICP alone) is tied to
    // the others only through the chunk chain.
    const bool matchable = static_cast<int>(keyframes[kf].keypoints.size()) >=
                           std::max(1, options_.min_frame_keypoints);
    // Its predicted pose: the previous keyframe's chained with the previous
    // chunk's local pose of this frame.
    std::optional<Pose3d> prior;
    if (kf == 0) {
      prior = Pose3d::Identity();
    } else if (keyframe_prior.back()) {
      const ChunkResult& prev = chunks[result->keyframe_chunk[kf - 1]];
      const int local = frame - prev.first_frame;
      if (local >= 0 && local < prev.num_frames &&
          prev.anchor_from_cam[local]) {
        prior = *keyframe_prior.back() * *prev.anchor_from_cam[local];
      }
    }
    const std::vector<int> candidates =
        matchable ? GlobalCandidates(matchable_keyframes, keyframe_prior, prior,
                                     kf - 1, options_.global_max_candidates,
                                     options_.global_candidate_angle_deg)
                  : std::vector<int>();
    const std::vector<FramePair> pair_list = PairsToEarlier(kf, candidates);
    if (matchable) matchable_keyframes.push_back(kf);
    StatusOr<std::vector<PairCorrespondences>> matched =
        MatchFramePairs(keyframes, pair_list, options_.front_end, num_threads_);
    if (!matched.ok()) return matched.status();
    for (size_t q = 0; q < pair_list.size(); ++q) {
      (*matched)[q].frame_i = pair_list[q].first;
      (*matched)[q].frame_j = pair_list[q].second;
    }
    const PairCorrespondences* best = nullptr;
    for (const PairCorrespondences& p : *matched) {
      if (p.accepted && keyframe_prior[p.frame_i] &&
          (best == nullptr ||
           p.correspondences.size() > best->correspondences.size())) {
        best = &p;
      }
    }
    if (!prior && best != nullptr) {
      prior = *keyframe_prior[best->frame_i] * best->cam_i_from_cam_j;
    }
    keyframe_prior.push_back(prior);
    for (PairCorrespondences& p : *matched) {
      result->summary.correspondences.Add(p);
      if (p.accepted) {
        p.raw_matches.clear();
        p.raw_accepted.clear();
        result->pairs.push_back(std::move(p));
      }
    }
  }
  return Status();
}

namespace {

// Initial keyframe poses (step 2), with the reason for each keyframe left
// without one in *why, and the virtual correspondences that keep a chunk
// link not also found by global matching in *chain_sparse (link_points per
// link).
std::vector<std::optional<Pose3d>> InitialKeyframePoses(
    const std::vector<ChunkResult>& chunks, const std::vector<Frame>& keyframes,
    const GlobalResult& result, int link_points, std::vector<std::string>* why,
    std::vector<SparseCorrespondence>* chain_sparse) {
  const int num_keyframes = static_cast<int>(result.keyframe_chunk.size());
  std::vector<std::optional<Pose3d>> initial(num_keyframes);
  std::map<PairKey, const PairCorrespondences*> accepted;
  for (const PairCorrespondences& p : result.pairs) {
    accepted[{p.frame_i, p.frame_j}] = &p;
  }
  for (int kf = 0; kf < num_keyframes; ++kf) {
    if (kf == 0) {
      initial[kf] = Pose3d::Identity();
      continue;
    }
    const ChunkResult& prev = chunks[result.keyframe_chunk[kf - 1]];
    const int local = result.keyframe_frame[kf] - prev.first_frame;
    if (initial[kf - 1] && local >= 0 && local < prev.num_frames &&
        prev.anchor_from_cam[local]) {
      const Pose3d prev_from_kf = *prev.anchor_from_cam[local];
      initial[kf] = *initial[kf - 1] * prev_from_kf;
      if (!accepted.count({kf - 1, kf})) {
        // Keep the local link in the global problem.
        for (const Vector3d& p :
             internal::LinkPoints(keyframes[kf], link_points)) {
          SparseCorrespondence s;
          s.frame_i = kf - 1;
          s.frame_j = kf;
          s.point_in_cam_j = p;
          s.point_in_cam_i = prev_from_kf * p;
          chain_sparse->push_back(s);
        }
      }
      continue;
    }
    // Otherwise: the best accepted match to an earlier placed keyframe.
    const PairCorrespondences* best = nullptr;
    for (int e = 0; e < kf; ++e) {
      auto it = accepted.find({e, kf});
      if (it == accepted.end() || !initial[e]) continue;
      if (best == nullptr ||
          it->second->correspondences.size() > best->correspondences.size()) {
        best = it->second;
      }
    }
    if (best != nullptr) {
      initial[kf] = *initial[best->frame_i] * best->cam_i_from_cam_j;
    } else {
      (*why)[kf] = "keyframe " + std::to_string(keyframes[kf].id) +
                   " has no valid link to earlier keyframes";
    }
  }
  return initial;
}

}  // namespace

void GlobalStage::Solve(const std::vector<ChunkResult>& chunks,
                        const std::vector<Frame>& keyframes,
                        GlobalResult* result) const {
  const int num_keyframes = static_cast<int>(result->keyframe_chunk.size());
  result->keyframe_why.assign(num_keyframes, std::string());
  std::vector<SparseCorrespondence> chain_sparse;
  const std::vector<std::optional<Pose3d>> initial_poses = InitialKeyframePoses(
      chunks, keyframes, *result, options_.global_chain_link_points,
      &result->keyframe_why, &chain_sparse);
  std::vector<int>& to_problem = result->keyframe_to_problem;
  to_problem.assign(num_keyframes, -1);
  std::vector<int> problem_to_kf;
  for (int kf = 0; kf < num_keyframes; ++kf) {
    if (!initial_poses[kf]) continue;
    to_problem[kf] = static_cast<int>(problem_to_kf.size());
    problem_to_kf.push_back(kf);
    result->initial_poses.push_back(*initial_poses[kf]);
    result->problem_frames.push_back(keyframes[kf].id);
  }
  BundleProblem& global = result->problem;
  global = BundleProblem(result->initial_poses);
  auto add_sparse = [&](const SparseCorrespondence& s) {
    const int pi = to_problem[s.frame_i], pj = to_problem[s.frame_j];
    if (pi < 0 || pj < 0) return;
    SparseCorrespondence c = s;
    c.frame_i = pi;
    c.frame_j = pj;
    global.sparse().push_back(c);
  };
  for (const PairCorrespondences& p : result->pairs) {
    for (const Correspondence& c : p.correspondences) {
      SparseCorrespondence s;
      s.frame_i = p.frame_i;
      s.frame_j = p.frame_j;
      s.point_in_cam_i = c.point_in_cam_i;
      s.point_in_cam_j = c.point_in_cam_j;
      add_sparse(s);
    }
  }
  for (const SparseCorrespondence& s : chain_sparse) add_sparse(s);
  LevelSummary& summary = result->summary;
  result->keyframe_ok.assign(num_keyframes, false);
  if (global.NumPoses() > 0) {
    if (global.NumPoses() > 1) {
      bool usable = true;
      const std::vector<PairKey> removed = SolveWithOutlierRemoval(
          options_.global, false, num_threads_, &global, &summary.solves,
          &summary.max_residual, &usable);
      summary.correspondences.num_removed_by_residual =
          static_cast<int>(removed.size());
      if (!usable) {
        summary.message = "global " + LastSolveFailure(summary.solves) +
                          "; the keyframes keep the poses of its last "
                          "accepted step";
      }
    }
    const std::vector<bool> connected = ConnectedPoses(global);
    // Disconnected keyframes leave the problem.
    for (size_t q = 0; q < problem_to_kf.size(); ++q) {
      const int kf = problem_to_kf[q];
      if (connected[q]) {
        result->keyframe_ok[kf] = true;
      } else {
        result->keyframe_why[kf] =
            "keyframe " + std::to_string(keyframes[kf].id) +
            " lost every global link (pairs with residual > " +
            FormatDouble(options_.global.max_residual, 3) + " m removed)";
      }
    }
    if (options_.global.dense && global.NumPoses() > 1) {
      for (const int kf : problem_to_kf) {
        global.dense_frames().push_back(keyframes[kf].dense);
      }
      std::set<PairKey> pairs_with_sparse;
      for (const SparseCorrespondence& s : global.sparse()) {
        pairs_with_sparse.insert({s.frame_i, s.frame_j});
      }
      for (const PairKey& p : pairs_with_sparse) {
        if (connected[p.first] && connected[p.second]) {
          global.dense_pairs().push_back({p.first, p.second});
        }
      }
      if (!SolveLevel(options_.global, true, num_threads_, &global,
                      &summary.solves) &&
          summary.message.empty()) {
        summary.message = "global dense " + LastSolveFailure(summary.solves) +
                          "; the keyframes keep the poses of its last "
                          "accepted step";
      }
      summary.max_residual = MaxResidual(global);
    }
  }
  summary.num_poses = global.NumPoses();
  summary.num_sparse = static_cast<int>(global.sparse().size());
  summary.num_dense_pairs = static_cast<int>(global.dense_pairs().size());
}

}  // namespace bundle
