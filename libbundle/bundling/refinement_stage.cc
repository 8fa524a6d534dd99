#include "libbundle/bundling/refinement_stage.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "libbundle/bundling/internal/frame_links.h"
#include "libbundle/bundling/level_solve.h"
#include "libbundle/correspondences/correspondence_filter.h"
#include "libbundle/frames/depth_timing.h"
#include "libbundle/frames/frame.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/string_util.h"
#include "solvers/solver.h"

namespace bundle {
namespace {

// The problem over the placed frames with their sparse correspondences, and
// the pairs that are dense candidates (problem indices, i < j).
struct RefinementProblem {
  BundleProblem problem;
  std::vector<int> to_problem;    // per sequence frame, -1: not placed
  std::vector<int> from_problem;  // sequence frame of each pose
  std::vector<Pose3d> initial;
  std::set<PairKey> candidates;
};

RefinementProblem BuildProblem(const std::vector<ChunkResult>& chunks,
                               const GlobalResult& global,
                               const std::vector<std::optional<Pose3d>>& poses,
                               const RefineOptions& options) {
  RefinementProblem r;
  const int num_frames = static_cast<int>(poses.size());
  r.to_problem.assign(num_frames, -1);
  for (int f = 0; f < num_frames; ++f) {
    if (!poses[f]) continue;
    r.to_problem[f] = static_cast<int>(r.from_problem.size());
    r.from_problem.push_back(f);
    r.initial.push_back(*poses[f]);
  }
  r.problem = BundleProblem(r.initial);
  std::set<PairKey> sparse_pairs;
  auto add = [&](SparseCorrespondence s) {
    const int pi = r.to_problem[s.frame_i], pj = r.to_problem[s.frame_j];
    if (pi < 0 || pj < 0) return;
    s.frame_i = pi;
    s.frame_j = pj;
    sparse_pairs.insert({std::min(pi, pj), std::max(pi, pj)});
    r.problem.sparse().push_back(s);
  };
  for (const ChunkResult& chunk : chunks) {
    for (const SparseCorrespondence& s : chunk.sparse) add(s);
  }
  std::set<PairKey> global_kept;
  std::set<PairKey> keyframe_pairs;  // problem indices
  for (const SparseCorrespondence& s : global.problem.sparse()) {
    global_kept.insert({s.frame_i, s.frame_j});
  }
  const std::vector<int>& kf_to_problem = global.keyframe_to_problem;
  for (const PairCorrespondences& p : global.pairs) {
    const int pi = kf_to_problem[p.frame_i], pj = kf_to_problem[p.frame_j];
    if (pi < 0 || pj < 0 || !global_kept.count({pi, pj})) continue;
    const int frame_i = global.keyframe_frame[p.frame_i];
    const int frame_j = global.keyframe_frame[p.frame_j];
    for (const Correspondence& c : p.correspondences) {
      SparseCorrespondence s;
      s.frame_i = frame_i;
      s.frame_j = frame_j;
      s.point_in_cam_i = c.point_in_cam_i;
      s.point_in_cam_j = c.point_in_cam_j;
      add(s);
    }
    const int fi = r.to_problem[frame_i], fj = r.to_problem[frame_j];
    if (fi >= 0 && fj >= 0) {
      keyframe_pairs.insert({std::min(fi, fj), std::max(fi, fj)});
    }
  }
  for (size_t q = 0; q < r.from_problem.size(); ++q) {
    const int f = r.from_problem[q];
    for (int offset = 1; offset <= options.max_neighbor_offset; offset *= 2) {
      if (f - offset >= 0 && r.to_problem[f - offset] >= 0) {
        r.candidates.insert({r.to_problem[f - offset], static_cast<int>(q)});
      }
    }
  }
  for (const PairKey& p : sparse_pairs) {
    if (options.dense_chunk_pairs || keyframe_pairs.count(p)) {
      r.candidates.insert(p);
    }
  }
  return r;
}

// One dense level: cache size and pixel stride.
struct DenseLevel {
  int width = 0;
  int height = 0;
  int stride = 1;
};

std::vector<DenseLevel> DenseLevels(const BundlingOptions& options) {
  const RefineOptions& refine = options.refine;
  const DenseCacheOptions& cache = options.front_end.frames.dense;
  std::vector<int> widths = refine.dense_level_widths;
  if (widths.empty()) widths = {cache.width};
  std::vector<DenseLevel> levels;
  for (size_t k = 0; k < widths.size(); ++k) {
    DenseLevel level;
    level.width = widths[k];
    level.height =
        k == 0 ? cache.height
               : static_cast<int>(std::lround(static_cast<double>(widths[k]) *
                                              cache.height / cache.width));
    const std::vector<int>& strides = refine.dense_level_strides;
    level.stride = strides.empty() ? refine.terms.dense_pixel_stride
                                   : strides[std::min(k, strides.size() - 1)];
    levels.push_back(level);
  }
  return levels;
}

// The caches of `frames` (sequence indices) at `level`, re-read from
// `reader` and moved to their colour time with `poses` (sequence frames).
// An error names the frame.
Status BuildLevelCaches(const SequenceReader& reader,
                        const FrameOptions& frame_options,
                        const DenseLevel& level, const std::vector<int>& frames,
                        const std::vector<std::optional<Pose3d>>& poses,
                        int num_threads, std::vector<DenseFrame>* caches) {
  std::vector<FrameTimestamps> stamps(poses.size());
  for (size_t f = 0; f < poses.size(); ++f) {
    stamps[f] = {reader.Frame(static_cast<int>(f)).timestamp,
                 reader.Frame(static_cast<int>(f)).depth_timestamp};
  }
  const std::vector<std::optional<Pose3d>> color_from_depth =
      EstimateColorFromDepth(stamps, poses, frame_options.depth_timing);
  caches->assign(frames.size(), DenseFrame());
  std::vector<Status> errors(frames.size());
  ParallelFor(
      0, static_cast<int64_t>(frames.size()), num_threads, [&](int64_t k) {
        const int f = frames[k];
        StatusOr<RgbdFrame> rgbd = reader.ReadFrame(f);
        if (!rgbd.ok()) {
          errors[k] = rgbd.status();
          return;
        }
        StatusOr<DenseFrame> dense =
            BuildDenseFrameAt(rgbd->color, rgbd->depth, reader.info().camera,
                              frame_options, level.width, level.height);
        if (!dense.ok()) {
          errors[k] = dense.status();
          return;
        }
        (*caches)[k] = color_from_depth[f]
                           ? WarpDenseFrame(*dense, *color_from_depth[f],
                                            frame_options.depth_timing)
                           : std::move(*dense);
      });
  for (size_t k = 0; k < frames.size(); ++k) {
    if (!errors[k].ok()) {
      return Status(errors[k].code(), "frame " + std::to_string(frames[k]) +
                                          ": " + errors[k].message());
    }
  }
  return Status::Ok();
}

// Sets each term's weight of `terms` to its weight in `factors` over its
// estimated sigma^2 (terms without a sigma keep the factor).
TermWeightEstimate WeightsFromSigmas(const TermSigmas& sigmas,
                                     const BundleTermOptions& factors,
                                     BundleTermOptions* terms) {
  auto weight = [](double factor, double sigma) {
    return sigma > 0.0 ? factor / (sigma * sigma) : factor;
  };
  terms->sparse_weight = weight(factors.sparse_weight, sigmas.sparse);
  terms->depth_weight = weight(factors.depth_weight, sigmas.depth);
  terms->color_weight = weight(factors.color_weight, sigmas.color);
  TermWeightEstimate estimate;
  estimate.sigmas = sigmas;
  estimate.sparse_weight = terms->sparse_weight;
  estimate.depth_weight = terms->depth_weight;
  estimate.color_weight = terms->color_weight;
  return estimate;
}

}  // namespace

LevelSummary RefinementStage::Run(
    const std::vector<ChunkResult>& chunks, const GlobalResult& global,
    std::vector<DenseFrame>* dense,
    std::vector<std::optional<Pose3d>>* poses) const {
  LevelSummary summary;
  const RefineOptions& refine = options_.refine;
  if (!refine.enabled) {
    summary.applied = false;
    summary.message = "disabled (refine.enabled = false)";
    return summary;
  }
  RefinementProblem r = BuildProblem(chunks, global, *poses, refine);
  if (r.from_problem.size() <= 1) return summary;
  BundleProblem& problem = r.problem;
  const std::vector<PairKey> candidate_list(r.candidates.begin(),
                                            r.candidates.end());
  std::vector<char> keep(candidate_list.size(), 0);
  ParallelFor(0, static_cast<int64_t>(candidate_list.size()), num_threads_,
              [&](int64_t c) {
                const auto [pi, pj] = candidate_list[c];
                const Pose3d& a = r.initial[pi];
                const Pose3d& b = r.initial[pj];
                if (internal::ViewAngleDeg(a, b) >= refine.max_view_angle_deg) {
                  return;
                }
                const DenseVerification v = VerifyDense(
                    (*dense)[r.from_problem[pj]], (*dense)[r.from_problem[pi]],
                    a.Inverse() * b, options_.front_end.filters);
                keep[c] = v.valid_fraction >= refine.min_valid_fraction;
              });
  // The caches move into the problem (no second copy of every frame's).
  for (const int f : r.from_problem) {
    problem.dense_frames().push_back(std::move((*dense)[f]));
  }
  for (size_t c = 0; c < candidate_list.size(); ++c) {
    if (keep[c]) {
      problem.dense_pairs().push_back(
          {candidate_list[c].first, candidate_list[c].second});
    }
  }
  SolverOptions solver = refine.solver;
  solver.num_threads = num_threads_;
  const std::vector<DenseLevel> levels = DenseLevels(options_);
  std::string level_note;
  for (size_t k = 0; k < levels.size(); ++k) {
    const DenseLevel& level = levels[k];
    if (k > 0) {
      if (reader_ == nullptr) {
        level_note = "; dense levels from " + std::to_string(level.width) +
                     " px wide skipped (no sequence to re-read)";
        break;
      }
      std::vector<std::optional<Pose3d>> current(poses->size());
      for (size_t q = 0; q < r.from_problem.size(); ++q) {
        current[r.from_problem[q]] = problem.pose(static_cast<int>(q));
      }
      problem.dense_frames().clear();  // one level's caches at a time
      std::vector<DenseFrame> caches;
      const Status built =
          BuildLevelCaches(*reader_, options_.front_end.frames, level,
                           r.from_problem, current, num_threads_, &caches);
      if (!built.ok()) {
        // The poses of the levels solved so far stand, without dense terms
        // for the residual check below.
        problem.dense_pairs().clear();
        level_note = "; dense level " + std::to_string(level.width) + "x" +
                     std::to_string(level.height) +
                     " skipped: " + built.message();
        break;
      }
      problem.dense_frames() = std::move(caches);
    }
    problem.terms() = refine.terms;
    problem.terms().dense_pixel_stride = level.stride;
    // Gradient magnitudes are per pixel of the level: the same image
    // gradient is (width / first width) times smaller, its squared residual
    // that factor squared. Intensities keep their scale.
    if (refine.terms.dense.photometric_signal ==
            PhotometricSignal::kGradientMagnitude &&
        !refine.estimate_term_weights) {
      const double scale = static_cast<double>(level.width) /
                           static_cast<double>(levels[0].width);
      problem.terms().color_weight *= scale * scale;
    }
    if (refine.color_gain && problem.terms().color_weight > 0.0) {
      problem.EstimateColorGains();
    }
    const int passes =
        refine.estimate_term_weights ? refine.term_weight_passes : 1;
    for (int pass = 0; pass < passes; ++pass) {
      if (refine.estimate_term_weights) {
        // The sigmas' rows: at these poses and with the factors' terms on.
        problem.terms().sparse_weight = refine.terms.sparse_weight;
        problem.terms().depth_weight = refine.terms.depth_weight;
        problem.terms().color_weight = refine.terms.color_weight;
        summary.term_weights.push_back(WeightsFromSigmas(
            problem.EstimateTermSigmas(), refine.terms, &problem.terms()));
      }
      NllsProblem nlls = problem.BuildNllsProblem();
      summary.solves.push_back(Solve(solver, &nlls));
      if (!summary.solves.back().IsSolutionUsable()) break;
    }
    if (!summary.solves.back().IsSolutionUsable()) break;
  }
  summary.num_poses = problem.NumPoses();
  summary.num_sparse = static_cast<int>(problem.sparse().size());
  summary.num_dense_pairs = static_cast<int>(problem.dense_pairs().size());
  double max_change = 0.0;
  int worst_frame = -1;
  for (size_t q = 0; q < r.from_problem.size(); ++q) {
    const double change = (problem.pose(static_cast<int>(q)).translation() -
                           r.initial[q].translation())
                              .norm();
    if (change > max_change) {
      max_change = change;
      worst_frame = r.from_problem[q];
    }
  }
  summary.max_residual = MaxResidual(problem);
  const bool usable = summary.solves.back().IsSolutionUsable();
  if (!usable || max_change > refine.max_pose_change) {
    summary.applied = false;
    summary.message =
        !usable ? "refinement solve failed: " + summary.solves.back().message
                : "refinement rejected: frame " + std::to_string(worst_frame) +
                      " moved " + FormatDouble(max_change, 3) + " m (limit " +
                      FormatDouble(refine.max_pose_change, 3) + " m)";
    return summary;
  }
  for (size_t q = 0; q < r.from_problem.size(); ++q) {
    (*poses)[r.from_problem[q]] = problem.pose(static_cast<int>(q));
  }
  summary.message =
      "largest pose change " + FormatDouble(max_change, 3) + " m" + level_note;
  if (!summary.term_weights.empty()) {
    const TermSigmas& s = summary.term_weights.back().sigmas;
    summary.message += "; term sigmas (last solve) sparse " +
                       FormatDouble(s.sparse, 3) + ", depth " +
                       FormatDouble(1e3 * s.depth, 3) + " mm, colour " +
                       FormatDouble(s.color, 4);
  }
  return summary;
}

}  // namespace bundle
