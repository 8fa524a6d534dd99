// Trajectory accuracy exactly as the TUM RGB-D benchmark's tools define it
// (Sturm et al., IROS 2012; evaluate_ate.py and evaluate_rpe.py).
//
// Both take trajectories of world_from_cam poses (TUM ground truth is
// camera-to-world) and ignore estimated frames with valid = false, as TUM's
// tools skip the "# <timestamp> invalid" comment lines.
//
// ATE (evaluate_ate.py):
//   1. associate: every (gt a, est b) with |a - (b + offset)| < max_difference
//      is a candidate; candidates are taken greedily by increasing difference
//      (ties by gt then est timestamp), each timestamp used at most once;
//   2. align the matched estimated positions onto the ground-truth positions
//      by Horn's closed form (AlignPoints; no scale unless estimate_scale —
//      evaluate_ate.py itself only applies a fixed --scale);
//   3. error_k = || gt_k - (s R est_k + t) ||; report RMSE, mean, median
//      (mean of the middle two for an even count, as numpy), population std,
//      min and max.
//   For matched positions that are collinear or coincident the rotation about
//   the line is free; ATE then uses the alignment that maps the line's
//   direction onto its best target direction (every optimal alignment gives
//   the same errors), where AlignPoints refuses.
//   Beside it, the alignment of the views (gt_from_est_views, what a mesh is
//   mapped by): the same closed form over each matched camera's centre and
//   the points view_depth_m along its three axes. Positions alone leave the
//   rotation about a nearly straight path barely observed: on a hand-held
//   sweep a 0.15 mm ATE came with a 0.12 deg misalignment of every camera,
//   2-3 mm at the scene, which the views' alignment reduces to 0.01 deg.
//
// RPE (evaluate_rpe.py with --fixed_delta, --max_pairs 0):
//   index_k is the estimated frame's timestamp (unit s), its number (f), the
//   path length (m) or accumulated rotation angle (rad, deg) up to it; for
//   each i, j = the estimated frame whose index is closest to index_i + delta
//   (evaluate_rpe's find_closest_index; the pair is dropped when j is the
//   last frame — so with delta 1 frame the final pair is not evaluated);
//   the ground-truth frames are the ones closest in time to est_i and est_j
//   (+ offset), dropped when farther than twice the median GT interval; and
//     E = (est_i^-1 est_j)(gt_j^-1 gt_i)
//   with the estimated relative translation multiplied by `scale`. This is
//   what evaluate_rpe.py computes (ominus(ominus(est_j, est_i), ominus(gt_j,
//   gt_i))). The paper's E' = (gt_i^-1 gt_j)^-1 (est_i^-1 est_j) is E
//   conjugated by gt_i^-1 gt_j: the same rotation angle, and a translation
//   that differs by (R(E) - I) t(gt_i^-1 gt_j), second order in the errors.
//   Translational error = |t(E)|
//   in metres, rotational error = angle(E) reported in degrees. (The script
//   takes arccos((trace R - 1) / 2); this code takes the same angle from the
//   quaternion, which is exact for small angles.)
//   all_pairs = true evaluates every ordered pair (i, j) instead, as
//   evaluate_rpe.py does without --fixed_delta for fewer than 100 frames.
#ifndef LIBBUNDLE_EVAL_TRAJECTORY_EVAL_H_
#define LIBBUNDLE_EVAL_TRAJECTORY_EVAL_H_

#include <string>
#include <utility>
#include <vector>

#include "libbundle/geometry/alignment.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/status.h"

namespace bundle {

// Summary of a list of errors (numpy semantics).
struct ErrorStats {
  size_t count = 0;
  double rmse = 0;
  double mean = 0;
  double median = 0;
  double std = 0;  // population standard deviation (ddof = 0)
  double min = 0;
  double max = 0;
};

// Zero stats for an empty list.
ErrorStats ComputeErrorStats(const std::vector<double>& errors);

// evaluate_ate.py's associate(): pairs (gt index, est index) sorted by gt
// timestamp. Both trajectories must be sorted by timestamp.
std::vector<std::pair<size_t, size_t>> AssociateTimestamps(
    const Trajectory& gt, const Trajectory& est, double max_difference,
    double offset);

struct AteOptions {
  // Largest |t_gt - (t_est + offset)| for a match, seconds (evaluate_ate.py
  // --max_difference); strict.
  double max_difference = 0.02;
  // Added to the estimated timestamps, seconds (--offset).
  double offset = 0.0;
  // Estimate a similarity (Umeyama) instead of a rigid transform.
  bool estimate_scale = false;
  // gt_from_est_views: the distance of the points along each camera's axes,
  // metres of ground truth (the depth the scene is seen at).
  double view_depth_m = 1.0;

  bool Validate(std::string* error) const;
};

struct AteResult {
  // Matched (gt index, est index) into the trajectories passed in, sorted by
  // ground-truth timestamp.
  std::vector<std::pair<size_t, size_t>> matches;
  // Maps estimated positions onto ground truth: gt ≈ s R est + t.
  Similarity gt_from_est;
  // Maps the estimated cameras' views onto the ground truth's (centres and
  // points along their axes; same scale as gt_from_est): the alignment for
  // what the cameras saw, e.g. a mesh (AlignMesh).
  Similarity gt_from_est_views;
  std::vector<double> errors;  // metres, one per match
  ErrorStats translation;      // metres
  size_t num_gt = 0;           // ground-truth poses
  size_t num_est = 0;          // valid estimated poses
  size_t num_est_invalid = 0;  // estimated frames marked invalid
};

// DataError when no estimated pose has ground truth within max_difference
// (the message gives both time spans); InvalidArgument for bad options or
// trajectories not sorted by timestamp.
StatusOr<AteResult> ComputeAte(const Trajectory& gt, const Trajectory& est,
                               const AteOptions& options = AteOptions());

enum class RpeUnit { kFrames, kSeconds, kMetres, kRadians, kDegrees };

// "f", "s", "m", "rad", "deg" (also "frames", "seconds", "metres"/"meters",
// "radians", "degrees"); false for anything else.
bool ParseRpeUnit(const std::string& text, RpeUnit* unit);
// "f", "s", "m", "rad", "deg".
std::string RpeUnitName(RpeUnit unit);

struct RpeOptions {
  // Distance between the frames of a pair, in `unit` (--delta).
  double delta = 1.0;
  RpeUnit unit = RpeUnit::kSeconds;
  // Every ordered pair instead of fixed-delta pairs.
  bool all_pairs = false;
  // Added to the estimated timestamps, seconds (--offset).
  double offset = 0.0;
  // Multiplies the estimated relative translations (--scale).
  double scale = 1.0;

  bool Validate(std::string* error) const;
};

struct RpePair {
  size_t est_i = 0, est_j = 0;   // indices into the estimated trajectory
  size_t gt_i = 0, gt_j = 0;     // indices into the ground truth
  double translation_error = 0;  // metres
  double rotation_error = 0;     // radians
};

struct RpeResult {
  std::vector<RpePair> pairs;
  ErrorStats translation;  // metres
  ErrorStats rotation;     // degrees
};

// DataError as evaluate_rpe.py raises: fewer than two estimated poses overlap
// the ground truth in time, or fewer than two pairs could be evaluated.
StatusOr<RpeResult> ComputeRpe(const Trajectory& gt, const Trajectory& est,
                               const RpeOptions& options = RpeOptions());

}  // namespace bundle

#endif  // LIBBUNDLE_EVAL_TRAJECTORY_EVAL_H_
