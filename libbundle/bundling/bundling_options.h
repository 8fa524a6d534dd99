// Options of the hierarchical bundler (BundleFusion, Dai et al., TOG 2017,
// sec. 4): chunking, the local (intra-chunk) and global (keyframe) solves,
// and the final all-frame refinement that goes beyond BundleFusion.
//
// Config sections: bundling: (chunking, keyframes, threads), local:,
// global:, refine: (each with its own solver: subsection, e.g.
// "local.solver.pcg_max_iterations"). The front end (frames:, features:,
// matching:, filters:) is FrontEndOptions.
#ifndef LIBBUNDLE_BUNDLING_BUNDLING_OPTIONS_H_
#define LIBBUNDLE_BUNDLING_BUNDLING_OPTIONS_H_

#include <string>
#include <vector>

#include "libbundle/bundling/problem/bundle_problem.h"
#include "libbundle/correspondences/front_end.h"
#include "libbundle/registration/icp_options.h"
#include "solvers/solver_options.h"

namespace bundle {

// One level of the hierarchy (local or global).
struct LevelOptions {
  // The minimiser. BundleFusion: Gauss-Newton with PCG; local 2 GN x 100 PCG,
  // global 3 GN x 150 PCG. solver.max_iterations is the number of GN steps.
  SolverOptions solver;
  // Term weights and losses; depth_weight and color_weight are replaced per
  // GN step by the schedules below when those are non-empty.
  BundleTermOptions terms;
  // Dense depth weight of GN step k (the last entry repeats); empty = terms'.
  std::vector<double> depth_weight_schedule;
  // Dense colour weight of GN step k (the last entry repeats); empty = terms'.
  std::vector<double> color_weight_schedule;
  // Add dense terms between the matched pairs. For the global level they are
  // added only for the last solve (BundleFusion).
  bool dense = true;
  // After a solve, the pair with the largest max sparse residual above this
  // loses its correspondences and the solve repeats (metres; BundleFusion
  // 0.05-0.08).
  double max_residual = 0.05;
  // Limit of those remove-and-resolve rounds.
  int max_outlier_rounds = 20;
  // Before each solve with colour, estimate every dense pair's exposure
  // ratio at the current poses (BundleProblem::EstimateColorGains); false:
  // colours compared as recorded.
  bool color_gain = true;

  // Message names the key relative to the level, e.g. "max_residual = 0;
  // must be > 0"; BundlingOptions::Validate puts "local." etc. in front.
  // solver.num_threads must be 0: the levels solve on
  // BundlingOptions::num_threads threads.
  bool Validate(std::string* error) const;
};

// The final refinement over all frames (sparse + dense between overlapping
// frames).
struct RefineOptions {
  bool enabled = true;
  SolverOptions solver;
  BundleTermOptions terms;
  // Dense pairs: frame j against j - 1, j - 2, j - 4, ... (powers of two up
  // to this offset) and the frames of globally matched keyframe pairs, kept
  // when their view directions differ by less than max_view_angle_deg and
  // dense verification finds at least min_valid_fraction of valid pixels
  // consistent.
  int max_neighbor_offset = 8;
  double max_view_angle_deg = 60.0;  // degrees
  double min_valid_fraction = 0.2;   // of frame j's valid dense pixels
  // Dense pairs also for every other chunk pair with sparse matches
  // (offsets not a power of two); false keeps the powers of two and the
  // keyframe pairs only. false saves memory (fr1/xyz 300: 2218 -> 1435
  // pairs, peak 1364 -> 991 MB; the refinement's dense residuals are most of
  // the peak) but costs accuracy on fast motion (synthetic fast 40 frames:
  // ATE 1.15 -> 1.65 mm).
  bool dense_chunk_pairs = true;
  // The refinement is rejected (poses kept from propagation) when a frame
  // moves more than this from its propagated pose (metres).
  double max_pose_change = 0.1;
  // Coarse-to-fine dense levels: widths of the dense caches, coarsest first
  // and strictly increasing; heights keep the aspect of frames.dense. The
  // first must be frames.dense.width (the cache the earlier stages built);
  // a finer level's caches are built when it starts, from frames re-read
  // from the sequence (depth-time compensated with the poses of the level
  // before) and dropped after it, so one level's caches are held at a time.
  // Each level is one solve (refine.solver: until the relative cost change
  // is below solver.function_tolerance or solver.max_iterations). The dense
  // pairs are chosen once, at the first level. Empty: frames.dense.width
  // alone.
  std::vector<int> dense_level_widths;
  // Pixel stride of level k (the last entry repeats; empty:
  // terms.dense_pixel_stride), so finer levels can keep the residual count.
  std::vector<int> dense_level_strides;
  // As LevelOptions::color_gain, before each dense level's solve.
  bool color_gain = true;
  // Variance-component estimation (issue 15): before each solve of a dense
  // level, each term's weight becomes terms.<term>_weight / sigma^2, sigma
  // the robust standard deviation of one of its residual rows at the current
  // poses (BundleProblem::EstimateTermSigmas; after the colour gains). The
  // terms' weights are then dimensionless factors: 1 weighs a row by its
  // measured noise. normalize_terms still divides by the row count. A term
  // without rows that count (sigma 0) keeps its factor as its weight.
  bool estimate_term_weights = false;
  // Solves per dense level, each after estimating the weights again at the
  // poses the one before left (>= 1; only with estimate_term_weights).
  int term_weight_passes = 1;

  // As LevelOptions::Validate ("refine." in front from BundlingOptions).
  bool Validate(std::string* error) const;
};

struct BundlingOptions {
  FrontEndOptions front_end;
  // Frames per chunk and frames shared by consecutive chunks (BundleFusion
  // 11 and 1): chunk c starts at c * (chunk_size - chunk_overlap).
  int chunk_size = 11;
  int chunk_overlap = 1;
  // Global matching: a new keyframe is matched against at most this many
  // earlier keyframes, the nearest by pose predicted from the chunk chain
  // (camera distance in metres + view angle / global_candidate_angle_deg;
  // the previous keyframe always); 0 = all earlier keyframes (BundleFusion).
  int global_max_candidates = 12;
  // Degrees of view angle that rank a candidate as far as 1 m of camera
  // distance does (> 0).
  double global_candidate_angle_deg = 30.0;
  // Consecutive keyframes without an accepted match keep their chunk-chain
  // link in the global problem as this many virtual correspondences (the
  // later keyframe's keypoints, topped up from its dense cache; >= 3).
  int global_chain_link_points = 64;
  // Merged keypoints a keyframe carries at most (tracks seen in more chunk
  // frames first).
  int keyframe_max_features = 1024;
  // A frame with fewer keypoints or valid dense pixels than these has no
  // usable features / depth and is written as invalid.
  int min_frame_keypoints = 5;
  double min_frame_valid_depth_fraction = 0.05;
  // Chunk verification (dense check of the optimised chunk, per frame
  // against its nearest valid earlier frame): RMS distance and valid
  // fraction limits as in FilterOptions' dense verification.
  double verify_max_error = 0.075;          // metres
  double verify_min_valid_fraction = 0.05;  // of valid source pixels

  // ICP (libbundle/registration, projective point-to-plane) on the dense caches
  // of chunk frames, where keypoints fail (a white wall, motion blur):
  // A frame with depth but fewer than min_frame_keypoints keypoints, or
  // without an accepted keypoint match to an earlier chunk frame, is aligned
  // to the nearest earlier placed frame of its chunk, starting from that
  // frame's pose. It is placed when ICP converges with at least
  // icp.min_inliers inliers and the dense check (verify_*) passes; the pair
  // then joins the local solve with icp_correspondences sparse
  // correspondences (grid points of the frame's dense cache and their ICP
  // positions) and a dense pair. false: such frames are invalid.
  bool icp_fallback = true;
  int icp_correspondences = 64;
  // Chunk verification also aligns every frame by ICP to the frame it is
  // checked against, starting from the optimised relative pose; the frame
  // fails when ICP converges somewhere farther than these (ICP that does not
  // converge is no evidence either way).
  bool icp_verify = true;
  double icp_verify_max_translation = 0.03;  // metres
  double icp_verify_max_rotation_deg = 3.0;  // degrees
  // The ICP itself (config section "icp" under bundling:, keys as
  // IcpOptions). Defaults for the 80x60 cache: 2 levels, 10 + 10
  // iterations, 1 thread per alignment (chunks run frames in parallel).
  IcpOptions icp;

  LevelOptions local;
  LevelOptions global;
  RefineOptions refine;

  // Threads for feature extraction, matching and solving (<= 0: all).
  // Results do not depend on it.
  int num_threads = 0;

  // Defaults of DESIGN.md: local 2 GN x 100 PCG, global 3 GN x 150 PCG;
  // the refinement as configs/default.yaml's refine: section.
  BundlingOptions();

  // Validates every field and the children; messages name the full key
  // ("bundling.chunk_size = 1; must be >= 2").
  bool Validate(std::string* error) const;
};

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_BUNDLING_OPTIONS_H_
