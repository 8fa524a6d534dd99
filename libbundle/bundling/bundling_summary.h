// What the bundler's stages report: per frame, per chunk, per level of the
// hierarchy, and the time each part took. Plain values, shared by the stage
// types (frame_stage.h ... refinement_stage.h) and the driver (bundler.h).
#ifndef LIBBUNDLE_BUNDLING_BUNDLING_SUMMARY_H_
#define LIBBUNDLE_BUNDLING_BUNDLING_SUMMARY_H_

#include <map>
#include <string>
#include <vector>

#include "libbundle/bundling/problem/bundle_problem.h"
#include "libbundle/correspondences/correspondence_filter.h"
#include "libbundle/geometry/pose.h"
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
  // Adds another set's counts (e.g. every chunk's into the local total).
  void Add(const CorrespondenceStats& other);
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

// The weights of one solve from its terms' estimated noise
// (refine.estimate_term_weights): weight = factor / sigma^2, before
// normalize_terms divides it by the row count.
struct TermWeightEstimate {
  TermSigmas sigmas;
  double sparse_weight = 0.0;
  double depth_weight = 0.0;
  double color_weight = 0.0;
};

struct LevelSummary {
  CorrespondenceStats correspondences;
  std::vector<SolverSummary> solves;
  // Refinement with estimated term weights: one per solve, in its order.
  std::vector<TermWeightEstimate> term_weights;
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
  // Everything of the chunk stage after matching: chaining, the ICP
  // fallback, depth timing, the local solve, verification and the keyframe
  // merge (ChunkTimes::chain_solve_verify_s summed).
  double local_chain_solve_verify_s = 0.0;
  // Depth/colour time offset compensation of the chunk frames (part of
  // local_chain_solve_verify_s).
  double depth_timing_s = 0.0;
  double global_matching_s = 0.0;
  double global_solve_s = 0.0;
  double refine_s = 0.0;
  double total_s = 0.0;
};

// What the depth-offset pilot found and did (depth_offset.h; report.json's
// depth_timing block).
struct DepthOffsetEstimate {
  double stamped_offset_s = 0.0;  // median depth_timestamp - timestamp
  // The configured offset_correction_s and the estimate (seconds); the
  // estimate is meaningful when `estimated`.
  double configured_correction_s = 0.0;
  double estimated_correction_s = 0.0;
  double standard_error_s = 0.0;  // of the estimate (chunk spread)
  // The correction every stage uses (configured + estimate when applied).
  double applied_correction_s = 0.0;
  bool estimated = false;  // the pilot ran and found a minimum
  bool applied = false;
  // Relative cost drop at the estimate against the configured correction.
  double cost_drop = 0.0;
  int num_pilot_chunks = 0;
  // The summed cost curve: cost[i] at correction corrections_s[i].
  std::vector<double> corrections_s;
  std::vector<double> cost;
  std::string reason;    // why applied or not, with numbers
  double seconds = 0.0;  // the pilot's wall time
};

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_BUNDLING_SUMMARY_H_
