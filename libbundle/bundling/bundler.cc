#include "libbundle/bundling/bundler.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <set>
#include <utility>

#include "libbundle/features/feature_extractor.h"
#include "libbundle/frames/depth_timing.h"
#include "libbundle/tracking/icp.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/progress.h"
#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"
#include "solvers/solver.h"

namespace bundle {

void CorrespondenceStats::Add(const PairCorrespondences& pair) {
  ++num_pairs;
  if (pair.accepted) ++num_accepted;
  counts.raw += pair.counts.raw;
  counts.kabsch += pair.counts.kabsch;
  counts.degenerate += pair.counts.degenerate;
  counts.surface_area += pair.counts.surface_area;
  counts.dense_verify += pair.counts.dense_verify;
  if (!pair.accepted) ++rejected_at[FilterStageName(pair.stage)];
}

std::map<std::pair<int, int>, double> MaxPairResiduals(
    const BundleProblem& problem) {
  std::map<std::pair<int, int>, double> result;
  const std::vector<Pose3d> poses = problem.Poses();
  for (const SparseCorrespondence& c : problem.sparse()) {
    const double r = (poses[c.frame_i] * c.point_in_cam_i -
                      poses[c.frame_j] * c.point_in_cam_j)
                         .norm();
    double& worst = result[{c.frame_i, c.frame_j}];
    worst = std::max(worst, r);
  }
  return result;
}

namespace {

using PairKey = std::pair<int, int>;

// Solves with one GN step per schedule entry (weights of step k from the
// schedules), or in one call when there is no schedule. dense = false drops
// the dense terms. Stops after the first solve whose solution is not usable
// (SolverSummary::IsSolutionUsable) and returns false then.
bool SolveLevel(const LevelOptions& level, const SolverOptions& solver_in,
                bool dense, int num_threads, BundleProblem* problem,
                std::vector<SolverSummary>* solves) {
  SolverOptions solver = solver_in;
  solver.num_threads = num_threads;
  BundleTermOptions terms = level.terms;
  if (!dense) {
    terms.depth_weight = 0.0;
    terms.color_weight = 0.0;
  }
  const bool scheduled = dense && (!level.depth_weight_schedule.empty() ||
                                   !level.color_weight_schedule.empty());
  if (!scheduled) {
    problem->terms() = terms;
    NllsProblem nlls = problem->BuildNllsProblem();
    solves->push_back(Solve(solver, &nlls));
    return solves->back().IsSolutionUsable();
  }
  const int steps = solver.max_iterations;
  solver.max_iterations = 1;
  for (int k = 0; k < steps; ++k) {
    auto at = [k](const std::vector<double>& s, double fallback) {
      if (s.empty()) return fallback;
      return s[std::min<size_t>(k, s.size() - 1)];
    };
    terms.depth_weight =
        at(level.depth_weight_schedule, level.terms.depth_weight);
    terms.color_weight =
        at(level.color_weight_schedule, level.terms.color_weight);
    problem->terms() = terms;
    NllsProblem nlls = problem->BuildNllsProblem();
    solves->push_back(Solve(solver, &nlls));
    if (!solves->back().IsSolutionUsable()) return false;
  }
  return true;
}

// Removes every sparse correspondence and dense pair of `pair`.
void RemovePair(const PairKey& pair, BundleProblem* problem) {
  auto& sparse = problem->sparse();
  sparse.erase(std::remove_if(sparse.begin(), sparse.end(),
                              [&](const SparseCorrespondence& c) {
                                return c.frame_i == pair.first &&
                                       c.frame_j == pair.second;
                              }),
               sparse.end());
  auto& dense = problem->dense_pairs();
  dense.erase(std::remove_if(dense.begin(), dense.end(),
                             [&](const DensePair& d) {
                               return d.frame_i == pair.first &&
                                      d.frame_j == pair.second;
                             }),
              dense.end());
}

// Solve, then repeatedly drop the worst pair above level.max_residual and
// solve again. Returns the removed pairs; *max_residual is the final worst.
// A solve without a usable solution ends it with *usable = false: residuals
// at poses the solver did not produce are no evidence against a pair.
std::vector<PairKey> SolveWithOutlierRemoval(const LevelOptions& level,
                                             bool dense, int num_threads,
                                             BundleProblem* problem,
                                             std::vector<SolverSummary>* solves,
                                             double* max_residual,
                                             bool* usable) {
  std::vector<PairKey> removed;
  *usable = true;
  for (int round = 0;; ++round) {
    if (!SolveLevel(level, level.solver, dense, num_threads, problem, solves)) {
      *usable = false;
    }
    const auto residuals = MaxPairResiduals(*problem);
    PairKey worst_pair{-1, -1};
    double worst = 0.0;
    for (const auto& [pair, r] : residuals) {
      if (r > worst) {
        worst = r;
        worst_pair = pair;
      }
    }
    *max_residual = worst;
    if (!*usable || worst <= level.max_residual ||
        round >= level.max_outlier_rounds) {
      break;
    }
    RemovePair(worst_pair, problem);
    removed.push_back(worst_pair);
  }
  return removed;
}

// Why the last of `solves` gave no usable solution, e.g. "solve 2
// (gauss_newton/pcg) FAILURE: initial cost or gradient is not finite"
// (solves counted from 1 over the level).
std::string LastSolveFailure(const std::vector<SolverSummary>& solves) {
  const SolverSummary& failed = solves.back();
  return "solve " + std::to_string(solves.size()) + " (" + failed.solver +
         ") " + TerminationTypeName(failed.termination) + ": " + failed.message;
}

// Poses reachable from pose 0 through pairs with sparse correspondences.
std::vector<bool> Connected(const BundleProblem& problem, int root = 0) {
  const int n = problem.NumPoses();
  std::vector<std::vector<int>> adjacency(n);
  for (const SparseCorrespondence& c : problem.sparse()) {
    adjacency[c.frame_i].push_back(c.frame_j);
    adjacency[c.frame_j].push_back(c.frame_i);
  }
  std::vector<bool> seen(n, false);
  if (n == 0) return seen;
  std::vector<int> stack = {root};
  seen[root] = true;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int w : adjacency[v]) {
      if (!seen[w]) {
        seen[w] = true;
        stack.push_back(w);
      }
    }
  }
  return seen;
}

// Dense check of `target_from_source` in both directions (FilterOptions'
// projective thresholds, the bundler's error limits).
bool VerifyRelativePose(const DenseFrame& source, const DenseFrame& target,
                        const Pose3d& target_from_source,
                        const BundlingOptions& options, std::string* why) {
  const FilterOptions& filters = options.front_end.filters;
  for (int direction = 0; direction < 2; ++direction) {
    const DenseVerification v =
        direction == 0
            ? VerifyDense(source, target, target_from_source, filters)
            : VerifyDense(target, source, target_from_source.Inverse(),
                          filters);
    if (v.valid_fraction < options.verify_min_valid_fraction ||
        v.rms_distance > options.verify_max_error) {
      if (why != nullptr) {
        *why = "dense check: " + std::to_string(v.num_consistent) + " of " +
               std::to_string(v.num_valid) + " pixels consistent (fraction " +
               FormatDouble(v.valid_fraction, 3) + ", limit " +
               FormatDouble(options.verify_min_valid_fraction, 3) + "), rms " +
               FormatDouble(v.rms_distance, 3) + " m (limit " +
               FormatDouble(options.verify_max_error, 3) + ")";
      }
      return false;
    }
  }
  return true;
}

double ValidDepthFraction(const DenseFrame& dense) {
  if (dense.NumPixels() == 0) return 0.0;
  int valid = 0;
  for (int i = 0; i < dense.NumPixels(); ++i) valid += dense.HasValidDepth(i);
  return static_cast<double>(valid) / dense.NumPixels();
}

// Angle between the optical axes of two world_from_cam poses, degrees.
double ViewAngleDeg(const Pose3d& a, const Pose3d& b) {
  const Vector3d za = a.RotationMatrix().col(2);
  const Vector3d zb = b.RotationMatrix().col(2);
  return std::acos(std::clamp(za.dot(zb), -1.0, 1.0)) * 180.0 / M_PI;
}

// A frame as the front end gives it, or why it is unusable.
struct FrameSlot {
  Frame frame;
  bool usable = false;     // depth and keypoints
  bool has_depth = false;  // depth (ICP can place it without keypoints)
  std::string reason;
};

FrameSlot ComputeFrame(const SequenceReader& reader, int index,
                       const BundlingOptions& options) {
  FrameSlot slot;
  StatusOr<RgbdFrame> rgbd = reader.ReadFrame(index);
  if (!rgbd.ok()) {
    slot.reason = rgbd.status().message();
    return slot;
  }
  FrameOptions frame_options = options.front_end.frames;
  frame_options.num_threads = 1;
  StatusOr<Frame> frame = MakeFrame(*rgbd, reader.info().camera, frame_options,
                                    options.front_end.features);
  if (!frame.ok()) {
    slot.reason = frame.status().message();
    return slot;
  }
  slot.frame = std::move(*frame);
  const double depth_fraction = ValidDepthFraction(slot.frame.dense);
  if (depth_fraction < options.min_frame_valid_depth_fraction) {
    slot.reason =
        "no usable depth (" + FormatDouble(100.0 * depth_fraction, 3) +
        "% valid pixels in the dense cache, need " +
        FormatDouble(100.0 * options.min_frame_valid_depth_fraction, 3) + "%)";
    return slot;
  }
  slot.has_depth = true;
  if (static_cast<int>(slot.frame.keypoints.size()) <
      options.min_frame_keypoints) {
    slot.reason = "too few features (" +
                  std::to_string(slot.frame.keypoints.size()) +
                  " keypoints with depth, need " +
                  std::to_string(options.min_frame_keypoints) + ")";
    return slot;
  }
  slot.usable = true;
  return slot;
}

// Up to `count` valid points of a dense cache, evenly spread over its valid
// pixels in scan order (camera frame, metres).
std::vector<Vector3d> DenseGridPoints(const DenseFrame& dense, int count) {
  std::vector<int> valid;
  for (int i = 0; i < dense.NumPixels(); ++i) {
    if (dense.HasValidDepth(i)) valid.push_back(i);
  }
  std::vector<Vector3d> points;
  if (valid.empty() || count <= 0) return points;
  const int take = std::min<int>(count, static_cast<int>(valid.size()));
  for (int q = 0; q < take; ++q) {
    const size_t at = (static_cast<size_t>(q) * valid.size()) / take;
    points.push_back(dense.PointInCam(valid[at]));
  }
  return points;
}

// Points of `frame` that tie it rigidly to another frame in a virtual
// correspondence: its keypoints, topped up from the dense cache when it has
// fewer than `count`.
std::vector<Vector3d> LinkPoints(const Frame& frame, int count) {
  std::vector<Vector3d> points;
  for (const Keypoint& k : frame.keypoints) {
    if (static_cast<int>(points.size()) >= count) break;
    points.push_back(k.point_in_cam);
  }
  if (static_cast<int>(points.size()) < count) {
    for (const Vector3d& p : DenseGridPoints(
             frame.dense, count - static_cast<int>(points.size()))) {
      points.push_back(p);
    }
  }
  return points;
}

// The ICP pyramid of a dense cache (depth only).
StatusOr<IcpFrame> IcpFrameOf(const DenseFrame& dense,
                              const BundlingOptions& options) {
  const cv::Mat depth(dense.height, dense.width, CV_32FC1,
                      const_cast<float*>(dense.depth.data()));
  return BuildIcpFrame(depth, cv::Mat(), dense.camera, options.icp.num_levels,
                       cv::Mat(),
                       options.front_end.frames.dense.max_normal_depth_jump);
}

// ICP of `source` onto `target` from *target_from_source (overwritten on
// success). False with *why when the frames cannot be aligned.
bool AlignByIcp(const IcpFrame& source, const IcpFrame& target,
                const BundlingOptions& options, Pose3d* target_from_source,
                std::string* why) {
  Pose3d pose = *target_from_source;
  StatusOr<IcpSummary> icp = AlignFrames(source, target, options.icp, &pose);
  if (!icp.ok()) {
    *why = "ICP: " + icp.status().message();
    return false;
  }
  if (!icp->usable()) {
    *why = "ICP " + std::string(IcpTerminationName(icp->termination)) + ": " +
           icp->message;
    return false;
  }
  *target_from_source = pose;
  return true;
}

// A chunk pair tied by ICP instead of keypoints (chunk-local indices).
struct IcpLink {
  int frame_i = 0;
  int frame_j = 0;
  Pose3d cam_i_from_cam_j;
};

// The earlier keyframes a new keyframe is matched against: all of
// `matchable`, or with max_candidates > 0 and a predicted pose the
// max_candidates nearest by predicted pose (camera distance in metres + view
// angle / 30 degrees; `previous` always first, keyframes without a
// prediction last). Ascending indices.
std::vector<int> GlobalCandidates(
    const std::vector<int>& matchable,
    const std::vector<std::optional<Pose3d>>& priors,
    const std::optional<Pose3d>& prior, int previous, int max_candidates) {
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
              ViewAngleDeg(*priors[e], *prior) / 30.0;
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

// Union-find for the keyframe's keypoint tracks.
struct DisjointSets {
  explicit DisjointSets(int n) : parent(n) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  int Find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<int> parent;
};

// The chunk's keypoints merged into the anchor's camera.
Frame MergeKeyframe(const std::vector<FrameSlot>& chunk, int anchor,
                    const std::vector<std::optional<Pose3d>>& local_poses,
                    const std::vector<PairCorrespondences>& pairs,
                    const std::set<PairKey>& removed, int max_features) {
  const int n = static_cast<int>(chunk.size());
  std::vector<int> offset(n + 1, 0);
  for (int k = 0; k < n; ++k) {
    const int count = local_poses[k].has_value()
                          ? static_cast<int>(chunk[k].frame.keypoints.size())
                          : 0;
    offset[k + 1] = offset[k] + count;
  }
  DisjointSets sets(offset[n]);
  for (const PairCorrespondences& pair : pairs) {
    if (!pair.accepted || removed.count({pair.frame_i, pair.frame_j})) continue;
    if (!local_poses[pair.frame_i] || !local_poses[pair.frame_j]) continue;
    for (const Correspondence& c : pair.correspondences) {
      sets.Union(offset[pair.frame_i] + c.keypoint_i,
                 offset[pair.frame_j] + c.keypoint_j);
    }
  }
  // Tracks by root (the smallest node: the earliest observation).
  struct Track {
    int root = 0;
    int count = 0;
    Vector3d sum = Vector3d::Zero();
  };
  std::map<int, Track> tracks;
  for (int k = 0; k < n; ++k) {
    if (!local_poses[k]) continue;
    const Pose3d& anchor_from_k = *local_poses[k];
    for (int p = 0; p < offset[k + 1] - offset[k]; ++p) {
      const int root = sets.Find(offset[k] + p);
      Track& track = tracks[root];
      track.root = root;
      ++track.count;
      track.sum += anchor_from_k * chunk[k].frame.keypoints[p].point_in_cam;
    }
  }
  std::vector<Track> ordered;
  ordered.reserve(tracks.size());
  for (const auto& entry : tracks) ordered.push_back(entry.second);
  std::stable_sort(
      ordered.begin(), ordered.end(),
      [](const Track& a, const Track& b) { return a.count > b.count; });
  const Frame& base = chunk[anchor].frame;
  Frame keyframe;
  keyframe.id = base.id;
  keyframe.timestamp = base.timestamp;
  keyframe.depth_timestamp = base.depth_timestamp;
  keyframe.camera = base.camera;
  keyframe.world_from_cam_gt = base.world_from_cam_gt;
  keyframe.dense = base.dense;
  std::vector<int> rows;
  std::vector<const cv::Mat*> sources;
  for (const Track& track : ordered) {
    if (static_cast<int>(keyframe.keypoints.size()) >= max_features) break;
    const Vector3d point = track.sum / track.count;
    if (!(point.z() > 0.0)) continue;
    const int k = static_cast<int>(
        std::upper_bound(offset.begin(), offset.end(), track.root) -
        offset.begin() - 1);
    const int p = track.root - offset[k];
    Keypoint keypoint = chunk[k].frame.keypoints[p];
    keypoint.point_in_cam = point;
    Vector2d pixel;
    base.camera.Project(point, &pixel);
    keypoint.pixel = pixel.cast<float>();
    keyframe.keypoints.push_back(keypoint);
    rows.push_back(p);
    sources.push_back(&chunk[k].frame.descriptors);
  }
  if (!rows.empty()) {
    keyframe.descriptors.create(static_cast<int>(rows.size()), sources[0]->cols,
                                sources[0]->type());
    for (size_t r = 0; r < rows.size(); ++r) {
      sources[r]->row(rows[r]).copyTo(keyframe.descriptors.row(r));
    }
  }
  return keyframe;
}

// Everything kept of a chunk after it was solved.
struct ChunkState {
  int first_frame = 0;
  int num_frames = 0;
  int anchor = -1;    // local index of the keyframe; -1: no valid frame
  int keyframe = -1;  // index into the keyframe list
  std::vector<std::optional<Pose3d>> anchor_from_cam;  // per local frame
  // Remaining local correspondences, in sequence frame indices.
  std::vector<SparseCorrespondence> sparse;
};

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
  std::vector<ChunkState> chunks;
  std::vector<Frame> keyframes;
  std::vector<int> keyframe_chunk;
  std::vector<int> matchable_keyframes;  // with keypoints to match
  // Keyframe poses predicted from the chunk chain (for candidate selection).
  std::vector<std::optional<Pose3d>> keyframe_prior;
  std::vector<PairCorrespondences> global_pairs;

  const int stride = options.chunk_size - options.chunk_overlap;
  Progress progress("bundling", num_frames, run.show_progress);
  std::vector<FrameSlot> carry;  // overlap frames of the previous chunk
  for (int start = 0; start == 0 || start + options.chunk_overlap < num_frames;
       start += stride) {
    const int n = std::min(options.chunk_size, num_frames - start);
    ChunkState state;
    state.first_frame = start;
    state.num_frames = n;
    ChunkSummary summary;
    summary.index = static_cast<int>(chunks.size());
    summary.first_frame = start;
    summary.last_frame = start + n - 1;

    // --- frames
    Timer timer;
    std::vector<FrameSlot> slots(n);
    const int num_carried = std::min<int>(carry.size(), n);
    for (int k = 0; k < num_carried; ++k) slots[k] = std::move(carry[k]);
    ParallelFor(num_carried, n, threads, [&](int64_t k) {
      slots[k] = ComputeFrame(reader, start + static_cast<int>(k), options);
    });
    for (int k = num_carried; k < n; ++k) {
      FrameResult& fr = result.frames[start + k];
      fr.num_keypoints = static_cast<int>(slots[k].frame.keypoints.size());
      if (!slots[k].usable) fr.reason = slots[k].reason;
    }
    result.times.features_s += timer.ElapsedSeconds();

    // --- local matching
    timer.Restart();
    // Frames the chunk can place: with keypoints, or (ICP) with depth.
    std::vector<bool> placeable(n);
    std::vector<Frame> frames(n);
    for (int k = 0; k < n; ++k) {
      placeable[k] =
          slots[k].usable || (options.icp_fallback && slots[k].has_depth);
      if (placeable[k]) frames[k] = slots[k].frame;
    }
    // ICP pyramids of the dense caches, built on first use.
    std::vector<std::optional<IcpFrame>> icp_frames(n);
    std::vector<std::string> icp_errors(n);
    auto icp_frame = [&](int k) -> const IcpFrame* {
      if (!icp_frames[k] && icp_errors[k].empty()) {
        StatusOr<IcpFrame> built = IcpFrameOf(frames[k].dense, options);
        if (built.ok()) {
          icp_frames[k] = std::move(*built);
        } else {
          icp_errors[k] = built.status().message();
        }
      }
      return icp_frames[k] ? &*icp_frames[k] : nullptr;
    };
    // ICP of chunk frame k onto frame i from *i_from_k.
    auto align = [&](int k, int i, Pose3d* i_from_k, std::string* why) {
      const IcpFrame* source = icp_frame(k);
      const IcpFrame* target = icp_frame(i);
      if (source == nullptr || target == nullptr) {
        *why = "no ICP pyramid: " + icp_errors[source == nullptr ? k : i];
        return false;
      }
      return AlignByIcp(*source, *target, options, i_from_k, why);
    };
    std::vector<FramePair> pairs;
    for (const FramePair& p : ChunkPairs(0, n - 1)) {
      if (slots[p.first].usable && slots[p.second].usable) pairs.push_back(p);
    }
    StatusOr<std::vector<PairCorrespondences>> matched =
        MatchFramePairs(frames, pairs, options.front_end, threads);
    if (!matched.ok()) return matched.status();
    // The filters name frames by Frame::id; use chunk-local indices.
    for (size_t q = 0; q < pairs.size(); ++q) {
      (*matched)[q].frame_i = pairs[q].first;
      (*matched)[q].frame_j = pairs[q].second;
    }
    for (const PairCorrespondences& p : *matched) {
      summary.correspondences.Add(p);
    }
    result.times.local_matching_s += timer.ElapsedSeconds();

    // --- initial chain
    timer.Restart();
    std::map<PairKey, const PairCorrespondences*> accepted;
    for (const PairCorrespondences& p : *matched) {
      if (p.accepted) accepted[{p.frame_i, p.frame_j}] = &p;
    }
    std::vector<std::optional<Pose3d>> chained(n);
    int anchor = -1;
    std::vector<std::string> why(n);
    std::vector<IcpLink> icp_links;
    for (int k = 0; k < n; ++k) {
      if (!placeable[k]) continue;
      if (anchor < 0) {
        anchor = k;
        chained[k] = Pose3d::Identity();
        continue;
      }
      for (int i = k - 1; i >= 0; --i) {
        auto it = accepted.find({i, k});
        if (chained[i] && it != accepted.end()) {
          chained[k] = *chained[i] * it->second->cam_i_from_cam_j;
          break;
        }
      }
      if (chained[k]) continue;
      why[k] = slots[k].usable ? "no accepted match to an earlier chunk frame"
                               : slots[k].reason;
      if (!options.icp_fallback) continue;
      int i = k - 1;
      while (i >= 0 && !chained[i]) --i;
      Pose3d i_from_k = Pose3d::Identity();
      std::string icp_why;
      if (align(k, i, &i_from_k, &icp_why) &&
          VerifyRelativePose(frames[k].dense, frames[i].dense, i_from_k,
                             options, &icp_why)) {
        chained[k] = *chained[i] * i_from_k;
        icp_links.push_back({i, k, i_from_k});
        ++summary.num_icp_fallback;
        why[k].clear();
      } else {
        why[k] += "; ICP fallback against frame " + std::to_string(start + i) +
                  " failed: " + icp_why;
      }
    }

    // --- depth/colour time offset: the chained poses give the camera motion
    // around each frame; its keypoints' points and dense cache move to its
    // colour time (depth_timing.h; a carried frame is already there) and the
    // correspondences are re-read from the moved keypoints.
    const DepthTimingOptions& timing = options.front_end.frames.depth_timing;
    if (timing.compensate) {
      Timer timing_timer;
      std::vector<const Frame*> timed(n);
      for (int k = 0; k < n; ++k) timed[k] = &frames[k];
      const std::vector<std::optional<Pose3d>> color_from_depth =
          EstimateColorFromDepth(timed, chained, timing);
      ParallelFor(0, n, threads, [&](int64_t k) {
        if (!color_from_depth[k]) return;
        CompensateDepthTime(*color_from_depth[k], timing, &frames[k]);
        slots[k].frame.keypoints = frames[k].keypoints;
        slots[k].frame.dense = frames[k].dense;
        slots[k].frame.depth_timestamp = frames[k].depth_timestamp;
        icp_frames[k].reset();
        icp_errors[k].clear();
      });
      for (PairCorrespondences& p : *matched) {
        for (Correspondence& c : p.correspondences) {
          c.point_in_cam_i =
              frames[p.frame_i].keypoints[c.keypoint_i].point_in_cam;
          c.point_in_cam_j =
              frames[p.frame_j].keypoints[c.keypoint_j].point_in_cam;
        }
      }
      result.times.depth_timing_s += timing_timer.ElapsedSeconds();
    }

    // --- local solve
    std::vector<std::optional<Pose3d>> solved = chained;
    std::set<PairKey> removed_local;
    // Why the chunk keeps its chained Kabsch poses instead of optimised ones
    // (the local solve failed or there was nothing to solve); empty: solved.
    std::string not_optimised;
    if (anchor >= 0) {
      std::vector<int> to_problem(n, -1), from_problem;
      std::vector<Pose3d> initial;
      for (int k = 0; k < n; ++k) {
        if (!chained[k]) continue;
        to_problem[k] = static_cast<int>(from_problem.size());
        from_problem.push_back(k);
        initial.push_back(*chained[k]);
      }
      BundleProblem problem(initial);
      for (int k : from_problem)
        problem.dense_frames().push_back(frames[k].dense);
      for (const auto& [key, pair] : accepted) {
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
        if (options.local.dense) problem.dense_pairs().push_back({pi, pj});
      }
      for (const IcpLink& link : icp_links) {
        const int pi = to_problem[link.frame_i], pj = to_problem[link.frame_j];
        for (const Vector3d& p : DenseGridPoints(frames[link.frame_j].dense,
                                                 options.icp_correspondences)) {
          SparseCorrespondence s;
          s.frame_i = pi;
          s.frame_j = pj;
          s.point_in_cam_j = p;
          s.point_in_cam_i = link.cam_i_from_cam_j * p;
          problem.sparse().push_back(s);
        }
        if (options.local.dense) problem.dense_pairs().push_back({pi, pj});
      }
      if (problem.NumPoses() > 1) {
        bool usable = true;
        const std::vector<PairKey> removed = SolveWithOutlierRemoval(
            options.local, options.local.dense, threads, &problem,
            &summary.solves, &summary.max_residual, &usable);
        for (const PairKey& r : removed) {
          removed_local.insert({from_problem[r.first], from_problem[r.second]});
        }
        summary.correspondences.num_removed_by_residual +=
            static_cast<int>(removed.size());
        if (!usable) {
          not_optimised = "local " + LastSolveFailure(summary.solves) +
                          "; using the chained Kabsch poses";
          // The residuals of the poses the chunk keeps.
          for (size_t q = 0; q < from_problem.size(); ++q) {
            problem.SetPose(static_cast<int>(q), *chained[from_problem[q]]);
          }
          summary.max_residual = 0.0;
          for (const auto& [pair, r] : MaxPairResiduals(problem)) {
            summary.max_residual = std::max(summary.max_residual, r);
          }
        }
      } else {
        not_optimised = "no local solve: frame " +
                        std::to_string(start + anchor) +
                        " is the only frame of the chunk placed";
      }
      const std::vector<bool> connected = Connected(problem);
      for (size_t q = 0; q < from_problem.size(); ++q) {
        const int k = from_problem[q];
        if (connected[q]) {
          if (not_optimised.empty()) {
            solved[k] = problem.pose(static_cast<int>(q));
          }
        } else {
          solved[k].reset();
          chained[k].reset();
          why[k] =
              "disconnected from the chunk after removing pairs with "
              "residual > " +
              FormatDouble(options.local.max_residual, 3) + " m";
        }
      }
      // Remaining local correspondences for the refinement.
      for (const SparseCorrespondence& s : problem.sparse()) {
        if (!connected[s.frame_i] || !connected[s.frame_j]) continue;
        SparseCorrespondence g = s;
        g.frame_i = start + from_problem[s.frame_i];
        g.frame_j = start + from_problem[s.frame_j];
        state.sparse.push_back(g);
      }
    }

    // --- verification: each frame against its nearest valid earlier frame
    auto failures = [&](const std::vector<std::optional<Pose3d>>& poses,
                        std::vector<std::string>* reasons) {
      std::vector<int> failed;
      int previous = -1;
      for (int k = 0; k < n; ++k) {
        if (!poses[k]) continue;
        if (previous >= 0) {
          std::string reason;
          const Pose3d prev_from_k = poses[previous]->Inverse() * *poses[k];
          bool ok = VerifyRelativePose(frames[k].dense, frames[previous].dense,
                                       prev_from_k, options, &reason);
          if (ok && options.icp_verify) {
            Pose3d icp_prev_from_k = prev_from_k;
            std::string icp_why;
            if (align(k, previous, &icp_prev_from_k, &icp_why)) {
              const Pose3d delta = prev_from_k.Inverse() * icp_prev_from_k;
              const double moved = delta.translation().norm();
              const double turned = RotationAngle(delta) * 180.0 / M_PI;
              if (moved > options.icp_verify_max_translation ||
                  turned > options.icp_verify_max_rotation_deg) {
                ok = false;
                reason = "ICP moves it by " + FormatDouble(moved, 3) + " m / " +
                         FormatDouble(turned, 3) + " deg (limits " +
                         FormatDouble(options.icp_verify_max_translation, 3) +
                         " m / " +
                         FormatDouble(options.icp_verify_max_rotation_deg, 3) +
                         " deg)";
              }
            }
          }
          if (!ok) {
            failed.push_back(k);
            if (reasons != nullptr) {
              (*reasons)[k] = "chunk verification against frame " +
                              std::to_string(start + previous) +
                              " failed: " + reason;
            }
          }
        }
        previous = k;
      }
      return failed;
    };
    std::vector<std::string> solved_reasons(n), chained_reasons(n);
    const std::vector<int> solved_failed = failures(solved, &solved_reasons);
    std::vector<std::optional<Pose3d>> final_poses = solved;
    summary.solution = not_optimised.empty() ? "optimised" : "kabsch";
    summary.message = not_optimised;
    if (!solved_failed.empty() && !not_optimised.empty()) {
      // `solved` are the chained poses already.
      summary.message += "; " + std::to_string(solved_failed.size()) +
                         " frame(s) failed chunk verification";
      for (int k : solved_failed) {
        final_poses[k].reset();
        why[k] = solved_reasons[k];
      }
    } else if (!solved_failed.empty()) {
      const std::vector<int> chained_failed =
          failures(chained, &chained_reasons);
      if (chained_failed.size() < solved_failed.size()) {
        final_poses = chained;
        summary.solution = "kabsch";
        summary.message = "optimised chunk failed verification for " +
                          std::to_string(solved_failed.size()) +
                          " frame(s); using the chained Kabsch poses";
        for (int k : chained_failed) {
          final_poses[k].reset();
          why[k] = chained_reasons[k];
        }
      } else {
        summary.message = std::to_string(solved_failed.size()) +
                          " frame(s) failed chunk verification";
        for (int k : solved_failed) {
          final_poses[k].reset();
          why[k] = solved_reasons[k];
        }
      }
    }
    if (anchor >= 0 && !final_poses[anchor]) anchor = -1;
    if (anchor < 0) {
      summary.solution = "failed";
      if (summary.message.empty()) {
        summary.message = "no frame of the chunk could be placed";
      }
    }
    state.anchor = anchor;
    state.anchor_from_cam = final_poses;
    for (int k = 0; k < n; ++k) {
      if (final_poses[k]) ++summary.num_valid_frames;
      FrameResult& fr = result.frames[start + k];
      if (!final_poses[k] && !why[k].empty() && placeable[k]) {
        fr.reason = why[k];
      }
    }
    // Drop local correspondences of frames that failed verification.
    state.sparse.erase(
        std::remove_if(state.sparse.begin(), state.sparse.end(),
                       [&](const SparseCorrespondence& s) {
                         return !final_poses[s.frame_i - start] ||
                                !final_poses[s.frame_j - start];
                       }),
        state.sparse.end());
    result.times.local_solve_s += timer.ElapsedSeconds();

    // --- keyframe and its global matches
    if (anchor >= 0) {
      timer.Restart();
      Frame keyframe =
          MergeKeyframe(slots, anchor, final_poses, *matched, removed_local,
                        options.keyframe_max_features);
      summary.keyframe = start + anchor;
      summary.num_keyframe_features =
          static_cast<int>(keyframe.keypoints.size());
      state.keyframe = static_cast<int>(keyframes.size());
      keyframes.push_back(std::move(keyframe));
      keyframe_chunk.push_back(static_cast<int>(chunks.size()));
      // A keyframe without keypoints (a chunk placed by ICP alone) is
      // tied to the others only through the chunk chain.
      const bool matchable =
          static_cast<int>(keyframes.back().keypoints.size()) >=
          std::max(1, options.min_frame_keypoints);
      // Its predicted pose: the previous keyframe's chained with the
      // previous chunk's local pose of this frame.
      std::optional<Pose3d> prior;
      if (state.keyframe == 0) {
        prior = Pose3d::Identity();
      } else if (!chunks.empty() && keyframe_prior.back()) {
        const ChunkState& prev = chunks[keyframe_chunk[state.keyframe - 1]];
        const int local = start + anchor - prev.first_frame;
        if (local >= 0 && local < prev.num_frames &&
            prev.anchor_from_cam[local]) {
          prior = *keyframe_prior.back() * *prev.anchor_from_cam[local];
        }
      }
      const std::vector<int> candidates =
          matchable ? GlobalCandidates(matchable_keyframes, keyframe_prior,
                                       prior, state.keyframe - 1,
                                       options.global_max_candidates)
                    : std::vector<int>();
      const std::vector<FramePair> global_pair_list =
          PairsToEarlier(state.keyframe, candidates);
      if (matchable) matchable_keyframes.push_back(state.keyframe);
      StatusOr<std::vector<PairCorrespondences>> global_matched =
          MatchFramePairs(keyframes, global_pair_list, options.front_end,
                          threads);
      if (!global_matched.ok()) return global_matched.status();
      for (size_t q = 0; q < global_pair_list.size(); ++q) {
        (*global_matched)[q].frame_i = global_pair_list[q].first;
        (*global_matched)[q].frame_j = global_pair_list[q].second;
      }
      const PairCorrespondences* best = nullptr;
      for (const PairCorrespondences& p : *global_matched) {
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
      for (PairCorrespondences& p : *global_matched) {
        result.global.correspondences.Add(p);
        if (p.accepted) {
          p.raw_matches.clear();
          p.raw_accepted.clear();
          global_pairs.push_back(std::move(p));
        }
      }
      result.times.global_matching_s += timer.ElapsedSeconds();
    }

    // --- keep the dense caches; carry the overlap frames
    for (int k = 0; k < n; ++k) {
      if (dense[start + k].NumPixels() == 0) {
        dense[start + k] = std::move(slots[k].frame.dense);
      }
    }
    carry.clear();
    for (int k = std::max(0, n - options.chunk_overlap); k < n; ++k) {
      FrameSlot copy;
      copy.usable = slots[k].usable;
      copy.reason = slots[k].reason;
      copy.has_depth = slots[k].has_depth;
      copy.frame = frames[k];
      if (placeable[k]) copy.frame.dense = dense[start + k];
      carry.push_back(std::move(copy));
    }
    progress.Advance(n - num_carried);
    chunks.push_back(std::move(state));
    result.chunks.push_back(std::move(summary));
  }
  progress.Finish();

  // --- global: initial keyframe poses
  Timer timer;
  const int num_keyframes = static_cast<int>(keyframes.size());
  std::vector<std::optional<Pose3d>> global_initial(num_keyframes);
  std::vector<std::string> keyframe_why(num_keyframes);
  std::map<PairKey, const PairCorrespondences*> global_accepted;
  for (const PairCorrespondences& p : global_pairs) {
    global_accepted[{p.frame_i, p.frame_j}] = &p;
  }
  // Chain constraints between consecutive keyframes from the chunk-local
  // solution (the next keyframe is a frame of the previous chunk).
  std::vector<SparseCorrespondence> chain_sparse;
  for (int kf = 0; kf < num_keyframes; ++kf) {
    if (kf == 0) {
      global_initial[kf] = Pose3d::Identity();
      continue;
    }
    const ChunkState& chunk = chunks[keyframe_chunk[kf]];
    const int frame = chunk.first_frame + chunk.anchor;
    const ChunkState& prev = chunks[keyframe_chunk[kf - 1]];
    const int local = frame - prev.first_frame;
    if (global_initial[kf - 1] && local >= 0 && local < prev.num_frames &&
        prev.anchor_from_cam[local]) {
      const Pose3d prev_from_kf = *prev.anchor_from_cam[local];
      global_initial[kf] = *global_initial[kf - 1] * prev_from_kf;
      if (!global_accepted.count({kf - 1, kf})) {
        // Keep the local link in the global problem.
        for (const Vector3d& p : LinkPoints(keyframes[kf], 64)) {
          SparseCorrespondence s;
          s.frame_i = kf - 1;
          s.frame_j = kf;
          s.point_in_cam_j = p;
          s.point_in_cam_i = prev_from_kf * p;
          chain_sparse.push_back(s);
        }
      }
      continue;
    }
    // Otherwise: the best accepted match to an earlier placed keyframe.
    const PairCorrespondences* best = nullptr;
    for (int e = 0; e < kf; ++e) {
      auto it = global_accepted.find({e, kf});
      if (it == global_accepted.end() || !global_initial[e]) continue;
      if (best == nullptr ||
          it->second->correspondences.size() > best->correspondences.size()) {
        best = it->second;
      }
    }
    if (best != nullptr) {
      global_initial[kf] =
          *global_initial[best->frame_i] * best->cam_i_from_cam_j;
    } else {
      keyframe_why[kf] = "keyframe " + std::to_string(keyframes[kf].id) +
                         " has no valid link to earlier keyframes";
    }
  }

  // --- global solve
  std::vector<int> kf_to_problem(num_keyframes, -1), problem_to_kf;
  std::vector<Pose3d> initial;
  for (int kf = 0; kf < num_keyframes; ++kf) {
    if (!global_initial[kf]) continue;
    kf_to_problem[kf] = static_cast<int>(problem_to_kf.size());
    problem_to_kf.push_back(kf);
    initial.push_back(*global_initial[kf]);
  }
  BundleProblem global(initial);
  result.global_initial_poses = initial;
  for (const int kf : problem_to_kf) {
    result.global_problem_frames.push_back(keyframes[kf].id);
  }
  auto add_global_sparse = [&](const SparseCorrespondence& s) {
    const int pi = kf_to_problem[s.frame_i], pj = kf_to_problem[s.frame_j];
    if (pi < 0 || pj < 0) return;
    SparseCorrespondence c = s;
    c.frame_i = pi;
    c.frame_j = pj;
    global.sparse().push_back(c);
  };
  for (const PairCorrespondences& p : global_pairs) {
    for (const Correspondence& c : p.correspondences) {
      SparseCorrespondence s;
      s.frame_i = p.frame_i;
      s.frame_j = p.frame_j;
      s.point_in_cam_i = c.point_in_cam_i;
      s.point_in_cam_j = c.point_in_cam_j;
      add_global_sparse(s);
    }
  }
  for (const SparseCorrespondence& s : chain_sparse) add_global_sparse(s);
  std::vector<bool> keyframe_ok(num_keyframes, false);
  if (global.NumPoses() > 0) {
    std::vector<PairKey> removed;
    if (global.NumPoses() > 1) {
      bool usable = true;
      removed = SolveWithOutlierRemoval(options.global, false, threads, &global,
                                        &result.global.solves,
                                        &result.global.max_residual, &usable);
      result.global.correspondences.num_removed_by_residual =
          static_cast<int>(removed.size());
      if (!usable) {
        result.global.message =
            "global " + LastSolveFailure(result.global.solves) +
            "; the keyframes keep the poses of its last accepted step";
      }
    }
    const std::vector<bool> connected = Connected(global);
    // Disconnected keyframes leave the problem.
    for (size_t q = 0; q < problem_to_kf.size(); ++q) {
      if (connected[q]) {
        keyframe_ok[problem_to_kf[q]] = true;
      } else {
        keyframe_why[problem_to_kf[q]] =
            "keyframe " + std::to_string(keyframes[problem_to_kf[q]].id) +
            " lost every global link (pairs with residual > " +
            FormatDouble(options.global.max_residual, 3) + " m removed)";
      }
    }
    if (options.global.dense && global.NumPoses() > 1) {
      for (size_t q = 0; q < problem_to_kf.size(); ++q) {
        global.dense_frames().push_back(keyframes[problem_to_kf[q]].dense);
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
      if (!SolveLevel(options.global, options.global.solver, true, threads,
                      &global, &result.global.solves) &&
          result.global.message.empty()) {
        result.global.message =
            "global dense " + LastSolveFailure(result.global.solves) +
            "; the keyframes keep the poses of its last accepted step";
      }
      double worst = 0.0;
      for (const auto& [pair, r] : MaxPairResiduals(global)) {
        worst = std::max(worst, r);
      }
      result.global.max_residual = worst;
    }
  }
  result.global.num_poses = global.NumPoses();
  result.global.num_sparse = static_cast<int>(global.sparse().size());
  result.global.num_dense_pairs = static_cast<int>(global.dense_pairs().size());
  result.times.global_solve_s = timer.ElapsedSeconds();

  // --- propagate
  std::vector<std::optional<Pose3d>> poses(num_frames);
  std::vector<int> frame_chunk(num_frames, -1);
  for (size_t c = 0; c < chunks.size(); ++c) {
    const ChunkState& chunk = chunks[c];
    const int kf = chunk.keyframe;
    for (int k = 0; k < chunk.num_frames; ++k) {
      const int f = chunk.first_frame + k;
      FrameResult& fr = result.frames[f];
      if (kf < 0) {
        if (!poses[f] && fr.reason.empty()) {
          fr.reason = "chunk " + std::to_string(c) + " has no valid frame";
        }
        continue;
      }
      if (!keyframe_ok[kf]) {
        if (!poses[f]) fr.reason = keyframe_why[kf];
        continue;
      }
      if (!chunk.anchor_from_cam[k]) continue;
      poses[f] = global.pose(kf_to_problem[kf]) * *chunk.anchor_from_cam[k];
      frame_chunk[f] = static_cast<int>(c);
      fr.reason.clear();
    }
  }

  // --- refinement over all frames
  timer.Restart();
  if (options.refine.enabled) {
    std::vector<int> to_problem(num_frames, -1), from_problem;
    std::vector<Pose3d> initial_frames;
    for (int f = 0; f < num_frames; ++f) {
      if (!poses[f]) continue;
      to_problem[f] = static_cast<int>(from_problem.size());
      from_problem.push_back(f);
      initial_frames.push_back(*poses[f]);
    }
    if (from_problem.size() > 1) {
      BundleProblem problem(initial_frames);
      std::set<PairKey> sparse_pairs;
      auto add = [&](SparseCorrespondence s) {
        const int pi = to_problem[s.frame_i], pj = to_problem[s.frame_j];
        if (pi < 0 || pj < 0) return;
        s.frame_i = pi;
        s.frame_j = pj;
        sparse_pairs.insert({std::min(pi, pj), std::max(pi, pj)});
        problem.sparse().push_back(s);
      };
      for (const ChunkState& chunk : chunks) {
        for (const SparseCorrespondence& s : chunk.sparse) add(s);
      }
      std::set<PairKey> global_kept;
      std::set<PairKey> refine_keyframe_pairs;  // problem indices
      for (const SparseCorrespondence& s : global.sparse()) {
        global_kept.insert({s.frame_i, s.frame_j});
      }
      for (const PairCorrespondences& p : global_pairs) {
        const int pi = kf_to_problem[p.frame_i], pj = kf_to_problem[p.frame_j];
        if (pi < 0 || pj < 0 || !global_kept.count({pi, pj})) continue;
        for (const Correspondence& c : p.correspondences) {
          SparseCorrespondence s;
          s.frame_i = keyframes[p.frame_i].id;
          s.frame_j = keyframes[p.frame_j].id;
          s.point_in_cam_i = c.point_in_cam_i;
          s.point_in_cam_j = c.point_in_cam_j;
          add(s);
        }
        const int fi = to_problem[keyframes[p.frame_i].id];
        const int fj = to_problem[keyframes[p.frame_j].id];
        if (fi >= 0 && fj >= 0) {
          refine_keyframe_pairs.insert({std::min(fi, fj), std::max(fi, fj)});
        }
      }
      // Dense candidates.
      std::set<PairKey> candidates;
      for (size_t q = 0; q < from_problem.size(); ++q) {
        const int f = from_problem[q];
        for (int offset = 1; offset <= options.refine.max_neighbor_offset;
             offset *= 2) {
          if (f - offset >= 0 && to_problem[f - offset] >= 0) {
            candidates.insert({to_problem[f - offset], static_cast<int>(q)});
          }
        }
      }
      for (const PairKey& p : sparse_pairs) {
        if (options.refine.dense_chunk_pairs ||
            refine_keyframe_pairs.count(p)) {
          candidates.insert(p);
        }
      }
      const std::vector<PairKey> candidate_list(candidates.begin(),
                                                candidates.end());
      std::vector<char> keep(candidate_list.size(), 0);
      ParallelFor(
          0, static_cast<int64_t>(candidate_list.size()), threads,
          [&](int64_t c) {
            const auto [pi, pj] = candidate_list[c];
            const Pose3d& a = initial_frames[pi];
            const Pose3d& b = initial_frames[pj];
            if (ViewAngleDeg(a, b) >= options.refine.max_view_angle_deg) {
              return;
            }
            const DenseVerification v =
                VerifyDense(dense[from_problem[pj]], dense[from_problem[pi]],
                            a.Inverse() * b, options.front_end.filters);
            keep[c] = v.valid_fraction >= options.refine.min_valid_fraction;
          });
      // The caches move into the problem (no second copy of every frame's);
      // nothing reads `dense` after the refinement.
      for (const int f : from_problem)
        problem.dense_frames().push_back(std::move(dense[f]));
      for (size_t c = 0; c < candidate_list.size(); ++c) {
        if (keep[c]) {
          problem.dense_pairs().push_back(
              {candidate_list[c].first, candidate_list[c].second});
        }
      }
      problem.terms() = options.refine.terms;
      SolverOptions solver = options.refine.solver;
      solver.num_threads = threads;
      NllsProblem nlls = problem.BuildNllsProblem();
      result.refine.solves.push_back(Solve(solver, &nlls));
      result.refine.num_poses = problem.NumPoses();
      result.refine.num_sparse = static_cast<int>(problem.sparse().size());
      result.refine.num_dense_pairs =
          static_cast<int>(problem.dense_pairs().size());
      double max_change = 0.0;
      int worst_frame = -1;
      for (size_t q = 0; q < from_problem.size(); ++q) {
        const double change = (problem.pose(static_cast<int>(q)).translation() -
                               initial_frames[q].translation())
                                  .norm();
        if (change > max_change) {
          max_change = change;
          worst_frame = from_problem[q];
        }
      }
      for (const auto& [pair, r] : MaxPairResiduals(problem)) {
        result.refine.max_residual = std::max(result.refine.max_residual, r);
      }
      const bool usable = result.refine.solves.back().IsSolutionUsable();
      if (!usable || max_change > options.refine.max_pose_change) {
        result.refine.applied = false;
        result.refine.message =
            !usable
                ? "refinement solve failed: " +
                      result.refine.solves.back().message
                : "refinement rejected: frame " + std::to_string(worst_frame) +
                      " moved " + FormatDouble(max_change, 3) + " m (limit " +
                      FormatDouble(options.refine.max_pose_change, 3) + " m)";
      } else {
        for (size_t q = 0; q < from_problem.size(); ++q) {
          poses[from_problem[q]] = problem.pose(static_cast<int>(q));
        }
        result.refine.message =
            "largest pose change " + FormatDouble(max_change, 3) + " m";
      }
    }
  } else {
    result.refine.applied = false;
    result.refine.message = "disabled (refine.enabled = false)";
  }
  result.times.refine_s = timer.ElapsedSeconds();

  for (int f = 0; f < num_frames; ++f) {
    FrameResult& fr = result.frames[f];
    fr.valid = poses[f].has_value();
    fr.chunk = frame_chunk[f];
    if (fr.valid) {
      fr.world_from_cam = *poses[f];
      fr.reason.clear();
    } else {
      if (fr.reason.empty()) fr.reason = "could not be placed";
      ++result.num_invalid_frames;
    }
  }
  result.global_problem = std::move(global);
  result.times.total_s = total_timer.ElapsedSeconds();
  return result;
}

}  // namespace bundle
