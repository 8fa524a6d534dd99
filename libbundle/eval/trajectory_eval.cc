#include "libbundle/eval/trajectory_eval.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

#include <Eigen/Eigenvalues>

#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

// numpy.median of a copy.
double Median(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// evaluate_rpe.py's find_closest_index, step for step (a binary search that
// keeps the first strictly closer element it visits).
size_t FindClosestIndex(const std::vector<double>& list, double t) {
  size_t beginning = 0;
  double difference = std::abs(list[0] - t);
  size_t best = 0;
  size_t end = list.size();
  while (beginning < end) {
    const size_t middle = (end + beginning) / 2;
    if (std::abs(list[middle] - t) < difference) {
      difference = std::abs(list[middle] - t);
      best = middle;
    }
    if (t == list[middle]) return middle;
    if (list[middle] > t) {
      end = middle;
    } else {
      beginning = middle + 1;
    }
  }
  return best;
}

Status CheckSorted(const Trajectory& trajectory, const char* name) {
  for (size_t i = 1; i < trajectory.size(); ++i) {
    if (!(trajectory[i].timestamp > trajectory[i - 1].timestamp)) {
      return InvalidArgument(std::string(name) + " trajectory: frame " +
                             std::to_string(i) +
                             " is not after the previous one; timestamps "
                             "must be strictly increasing");
    }
  }
  return Status::Ok();
}

// Indices of the valid frames.
std::vector<size_t> ValidIndices(const Trajectory& trajectory) {
  std::vector<size_t> indices;
  for (size_t i = 0; i < trajectory.size(); ++i) {
    if (trajectory[i].valid) indices.push_back(i);
  }
  return indices;
}

std::string Span(const Trajectory& trajectory) {
  if (trajectory.empty()) return "no poses";
  return std::to_string(trajectory.size()) + " poses, " +
         FormatDouble(trajectory.front().timestamp, 16) + " .. " +
         FormatDouble(trajectory.back().timestamp, 16) + " s";
}

// Horn/Umeyama via AlignPoints; for collinear or coincident sources (where
// the rotation about the line is free) an optimal alignment that maps the
// line onto its best-fitting target direction.
Similarity AlignForAte(const std::vector<Vector3d>& est,
                       const std::vector<Vector3d>& gt, bool estimate_scale) {
  Similarity sim;
  if (AlignPoints(est, gt, nullptr, estimate_scale, &sim)) return sim;
  const size_t n = est.size();
  Vector3d mean_est = Vector3d::Zero();
  Vector3d mean_gt = Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mean_est += est[i];
    mean_gt += gt[i];
  }
  mean_est /= static_cast<double>(n);
  mean_gt /= static_cast<double>(n);
  // Principal direction of the (collinear) source.
  Matrix3d cov = Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Vector3d d = est[i] - mean_est;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Matrix3d> eig(cov);
  const Vector3d direction = eig.eigenvectors().col(2);
  double sum_aa = 0;
  Vector3d target_direction = Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const double a = (est[i] - mean_est).dot(direction);
    sum_aa += a * a;
    target_direction += a * (gt[i] - mean_gt);
  }
  Matrix3d rotation = Matrix3d::Identity();
  double scale = 1.0;
  if (sum_aa > 0 && target_direction.norm() > 0) {
    rotation = Eigen::Quaterniond::FromTwoVectors(direction, target_direction)
                   .toRotationMatrix();
    if (estimate_scale) scale = target_direction.norm() / sum_aa;
  } else if (estimate_scale) {
    scale = sum_aa > 0 ? 0.0 : 1.0;
  }
  sim.scale = scale;
  sim.target_from_source =
      Pose3d(rotation, mean_gt - scale * rotation * mean_est);
  return sim;
}

// The camera's centre and the points `depth` along its axes.
std::array<Vector3d, 4> ViewPoints(const Pose3d& world_from_cam, double depth) {
  const Vector3d c = world_from_cam.translation();
  const Eigen::Matrix3d r = world_from_cam.rotation().toRotationMatrix();
  return {c, c + depth * r.col(0), c + depth * r.col(1), c + depth * r.col(2)};
}

// AteResult::gt_from_est_views: the estimate's axis points at
// view_depth_m / scale (its own unit), so that they land view_depth_m from
// its centres after the scale of the position alignment.
Similarity AlignViews(const Trajectory& gt, const Trajectory& est,
                      const std::vector<std::pair<size_t, size_t>>& matches,
                      double scale, const AteOptions& options) {
  std::vector<Vector3d> gt_points;
  std::vector<Vector3d> est_points;
  for (const auto& [a, b] : matches) {
    for (const Vector3d& p :
         ViewPoints(gt[a].world_from_cam, options.view_depth_m)) {
      gt_points.push_back(p);
    }
    for (const Vector3d& p :
         ViewPoints(est[b].world_from_cam,
                    scale > 0 ? options.view_depth_m / scale : 1.0)) {
      est_points.push_back(p);
    }
  }
  return AlignForAte(est_points, gt_points, options.estimate_scale);
}

}  // namespace

ErrorStats ComputeErrorStats(const std::vector<double>& errors) {
  ErrorStats stats;
  stats.count = errors.size();
  if (errors.empty()) return stats;
  double sum = 0;
  double sum_sq = 0;
  stats.min = errors[0];
  stats.max = errors[0];
  for (double e : errors) {
    sum += e;
    sum_sq += e * e;
    stats.min = std::min(stats.min, e);
    stats.max = std::max(stats.max, e);
  }
  const double n = static_cast<double>(errors.size());
  stats.mean = sum / n;
  stats.rmse = std::sqrt(sum_sq / n);
  double var = 0;
  for (double e : errors) var += (e - stats.mean) * (e - stats.mean);
  stats.std = std::sqrt(var / n);
  stats.median = Median(errors);
  return stats;
}

std::vector<std::pair<size_t, size_t>> AssociateTimestamps(
    const Trajectory& gt, const Trajectory& est, double max_difference,
    double offset) {
  // (difference, gt stamp, est stamp, gt index, est index); python sorts the
  // first three and timestamps are unique, so the indices never decide.
  std::vector<std::tuple<double, double, double, size_t, size_t>> candidates;
  std::vector<double> gt_stamps(gt.size());
  for (size_t a = 0; a < gt.size(); ++a) gt_stamps[a] = gt[a].timestamp;
  for (size_t b = 0; b < est.size(); ++b) {
    const double t = est[b].timestamp + offset;
    auto it = std::lower_bound(gt_stamps.begin(), gt_stamps.end(),
                               t - max_difference);
    // Step back one in case rounding put a candidate just below the bound.
    if (it != gt_stamps.begin()) --it;
    for (; it != gt_stamps.end() && *it <= t + max_difference; ++it) {
      const double diff = std::abs(*it - (est[b].timestamp + offset));
      if (diff < max_difference) {
        const size_t a = static_cast<size_t>(it - gt_stamps.begin());
        candidates.emplace_back(diff, gt[a].timestamp, est[b].timestamp, a, b);
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> gt_used(gt.size(), false);
  std::vector<bool> est_used(est.size(), false);
  std::vector<std::pair<size_t, size_t>> matches;
  for (const auto& candidate : candidates) {
    const size_t a = std::get<3>(candidate);
    const size_t b = std::get<4>(candidate);
    if (gt_used[a] || est_used[b]) continue;
    gt_used[a] = true;
    est_used[b] = true;
    matches.emplace_back(a, b);
  }
  std::sort(matches.begin(), matches.end());
  return matches;
}

bool AteOptions::Validate(std::string* error) const {
  if (!(max_difference > 0) || !std::isfinite(max_difference)) {
    *error = "ate.max_difference = " + FormatDouble(max_difference) +
             "; must be > 0 and finite";
    return false;
  }
  if (!std::isfinite(offset)) {
    *error = "ate.offset = " + FormatDouble(offset) + "; must be finite";
    return false;
  }
  if (!(view_depth_m > 0) || !std::isfinite(view_depth_m)) {
    *error = "ate.view_depth_m = " + FormatDouble(view_depth_m) +
             "; must be > 0 and finite";
    return false;
  }
  return true;
}

StatusOr<AteResult> ComputeAte(const Trajectory& gt, const Trajectory& est,
                               const AteOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  BUNDLE_RETURN_IF_ERROR(CheckSorted(gt, "ground-truth"));
  BUNDLE_RETURN_IF_ERROR(CheckSorted(est, "estimated"));
  const std::vector<size_t> valid = ValidIndices(est);
  Trajectory valid_est;
  for (size_t i : valid) valid_est.push_back(est[i]);
  const Trajectory valid_gt = ValidPoses(gt);
  std::vector<size_t> valid_gt_index = ValidIndices(gt);

  AteResult result;
  result.num_gt = valid_gt.size();
  result.num_est = valid_est.size();
  result.num_est_invalid = est.size() - valid_est.size();
  const std::vector<std::pair<size_t, size_t>> matches = AssociateTimestamps(
      valid_gt, valid_est, options.max_difference, options.offset);
  if (matches.empty()) {
    return DataError("no estimated pose has ground truth within " +
                     FormatDouble(options.max_difference) +
                     " s (ground truth: " + Span(valid_gt) + "; estimate: " +
                     Span(valid_est) + "); are these the right files?");
  }
  std::vector<Vector3d> gt_points;
  std::vector<Vector3d> est_points;
  for (const auto& [a, b] : matches) {
    gt_points.push_back(valid_gt[a].world_from_cam.translation());
    est_points.push_back(valid_est[b].world_from_cam.translation());
    result.matches.emplace_back(valid_gt_index[a], valid[b]);
  }
  result.gt_from_est =
      AlignForAte(est_points, gt_points, options.estimate_scale);
  for (size_t k = 0; k < matches.size(); ++k) {
    result.errors.push_back(
        (gt_points[k] - result.gt_from_est.Apply(est_points[k])).norm());
  }
  result.translation = ComputeErrorStats(result.errors);
  result.gt_from_est_views = AlignViews(valid_gt, valid_est, matches,
                                        result.gt_from_est.scale, options);
  return result;
}

bool ParseRpeUnit(const std::string& text, RpeUnit* unit) {
  static const std::pair<const char*, RpeUnit> kNames[] = {
      {"f", RpeUnit::kFrames},        {"frames", RpeUnit::kFrames},
      {"s", RpeUnit::kSeconds},       {"seconds", RpeUnit::kSeconds},
      {"m", RpeUnit::kMetres},        {"metres", RpeUnit::kMetres},
      {"meters", RpeUnit::kMetres},   {"rad", RpeUnit::kRadians},
      {"radians", RpeUnit::kRadians}, {"deg", RpeUnit::kDegrees},
      {"degrees", RpeUnit::kDegrees},
  };
  for (const auto& [name, value] : kNames) {
    if (text == name) {
      *unit = value;
      return true;
    }
  }
  return false;
}

std::string RpeUnitName(RpeUnit unit) {
  switch (unit) {
    case RpeUnit::kFrames:
      return "f";
    case RpeUnit::kSeconds:
      return "s";
    case RpeUnit::kMetres:
      return "m";
    case RpeUnit::kRadians:
      return "rad";
    case RpeUnit::kDegrees:
      return "deg";
  }
  return "?";
}

bool RpeOptions::Validate(std::string* error) const {
  if (!(delta >= 0) || !std::isfinite(delta)) {
    *error = "rpe.delta = " + FormatDouble(delta) + "; must be >= 0 and finite";
    return false;
  }
  if (!std::isfinite(offset)) {
    *error = "rpe.offset = " + FormatDouble(offset) + "; must be finite";
    return false;
  }
  if (!(scale > 0) || !std::isfinite(scale)) {
    *error = "rpe.scale = " + FormatDouble(scale) + "; must be > 0";
    return false;
  }
  return true;
}

StatusOr<RpeResult> ComputeRpe(const Trajectory& gt, const Trajectory& est,
                               const RpeOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  BUNDLE_RETURN_IF_ERROR(CheckSorted(gt, "ground-truth"));
  BUNDLE_RETURN_IF_ERROR(CheckSorted(est, "estimated"));
  const std::vector<size_t> est_index = ValidIndices(est);
  const std::vector<size_t> gt_index = ValidIndices(gt);
  const size_t n = est_index.size();
  if (n < 2 || gt_index.size() < 1) {
    return DataError(
        "RPE needs at least 2 estimated and 1 ground-truth pose (" +
        std::to_string(n) + " and " + std::to_string(gt_index.size()) +
        " valid)");
  }
  std::vector<double> stamps_est(n);
  std::vector<double> stamps_gt(gt_index.size());
  for (size_t k = 0; k < n; ++k) stamps_est[k] = est[est_index[k]].timestamp;
  for (size_t k = 0; k < gt_index.size(); ++k) {
    stamps_gt[k] = gt[gt_index[k]].timestamp;
  }
  auto est_pose = [&](size_t k) -> const Pose3d& {
    return est[est_index[k]].world_from_cam;
  };
  auto gt_pose = [&](size_t k) -> const Pose3d& {
    return gt[gt_index[k]].world_from_cam;
  };

  // evaluate_rpe.py's overlap check.
  std::vector<size_t> returned;
  for (double t_est : stamps_est) {
    const double t_gt =
        stamps_gt[FindClosestIndex(stamps_gt, t_est + options.offset)];
    const size_t back = FindClosestIndex(stamps_est, t_gt - options.offset);
    if (std::find(returned.begin(), returned.end(), back) == returned.end()) {
      returned.push_back(back);
    }
  }
  if (returned.size() < 2) {
    return DataError(
        "too few estimated timestamps overlap the ground truth (estimate: " +
        Span(ValidPoses(est)) + "; ground truth: " + Span(ValidPoses(gt)) +
        "); are these the right files?");
  }

  std::vector<std::pair<size_t, size_t>> pairs;
  if (options.all_pairs) {
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) pairs.emplace_back(i, j);
    }
  } else {
    std::vector<double> index(n, 0.0);
    for (size_t k = 0; k < n; ++k) {
      switch (options.unit) {
        case RpeUnit::kSeconds:
          index[k] = stamps_est[k];
          break;
        case RpeUnit::kFrames:
          index[k] = static_cast<double>(k);
          break;
        case RpeUnit::kMetres:
        case RpeUnit::kRadians:
        case RpeUnit::kDegrees:
          if (k > 0) {
            const Pose3d motion = est_pose(k).Inverse() * est_pose(k - 1);
            double step = 0;
            if (options.unit == RpeUnit::kMetres) {
              step = motion.translation().norm();
            } else {
              step = RotationAngle(motion);
              if (options.unit == RpeUnit::kDegrees) step *= 180.0 / M_PI;
            }
            index[k] = index[k - 1] + step;
          }
          break;
      }
    }
    for (size_t i = 0; i < n; ++i) {
      const size_t j = FindClosestIndex(index, index[i] + options.delta);
      if (j != n - 1) pairs.emplace_back(i, j);
    }
  }

  std::vector<double> gt_intervals;
  for (size_t k = 1; k < stamps_gt.size(); ++k) {
    gt_intervals.push_back(stamps_gt[k] - stamps_gt[k - 1]);
  }
  const double gt_max_time_difference =
      gt_intervals.empty() ? std::numeric_limits<double>::infinity()
                           : 2.0 * Median(gt_intervals);

  RpeResult result;
  std::vector<double> translation_errors;
  std::vector<double> rotation_errors_deg;
  for (const auto& [i, j] : pairs) {
    const double t_i = stamps_est[i] + options.offset;
    const double t_j = stamps_est[j] + options.offset;
    const size_t gi = FindClosestIndex(stamps_gt, t_i);
    const size_t gj = FindClosestIndex(stamps_gt, t_j);
    if (std::abs(stamps_gt[gi] - t_i) > gt_max_time_difference ||
        std::abs(stamps_gt[gj] - t_j) > gt_max_time_difference) {
      continue;
    }
    Pose3d est_motion = est_pose(i).Inverse() * est_pose(j);
    est_motion.translation() *= options.scale;
    const Pose3d error44 = est_motion * (gt_pose(gj).Inverse() * gt_pose(gi));
    RpePair pair;
    pair.est_i = est_index[i];
    pair.est_j = est_index[j];
    pair.gt_i = gt_index[gi];
    pair.gt_j = gt_index[gj];
    pair.translation_error = error44.translation().norm();
    pair.rotation_error = RotationAngle(error44);
    translation_errors.push_back(pair.translation_error);
    rotation_errors_deg.push_back(pair.rotation_error * 180.0 / M_PI);
    result.pairs.push_back(pair);
  }
  if (result.pairs.size() < 2) {
    return DataError("RPE: only " + std::to_string(result.pairs.size()) +
                     " frame pair(s) with delta " +
                     FormatDouble(options.delta) + " " +
                     RpeUnitName(options.unit) +
                     " have ground truth; need at least 2 (estimate: " +
                     Span(ValidPoses(est)) + ")");
  }
  result.translation = ComputeErrorStats(translation_errors);
  result.rotation = ComputeErrorStats(rotation_errors_deg);
  return result;
}

}  // namespace bundle
