#include "libbundle/correspondences/correspondence_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

#include <glog/logging.h>
#include <Eigen/Eigenvalues>

#include "libbundle/geometry/alignment.h"
#include "libbundle/geometry/epipolar.h"
#include "libbundle/util/validation.h"

namespace bundle {
namespace {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Rigid fit of the subset `indices`; false when degenerate.
bool FitSubset(const std::vector<Vector3d>& points_i,
               const std::vector<Vector3d>& points_j,
               const std::vector<int>& indices, Pose3d* cam_i_from_cam_j) {
  std::vector<Vector3d> src;
  std::vector<Vector3d> dst;
  src.reserve(indices.size());
  dst.reserve(indices.size());
  for (const int k : indices) {
    src.push_back(points_j[k]);
    dst.push_back(points_i[k]);
  }
  return AlignRigid(src, dst, cam_i_from_cam_j);
}

Matrix3d Covariance(const std::vector<Vector3d>& points, Vector3d* mean) {
  *mean = Vector3d::Zero();
  for (const Vector3d& p : points) *mean += p;
  *mean /= static_cast<double>(points.size());
  Matrix3d cov = Matrix3d::Zero();
  for (const Vector3d& p : points) {
    const Vector3d d = p - *mean;
    cov += d * d.transpose();
  }
  return cov / static_cast<double>(points.size());
}

std::string Num(double value) {
  std::ostringstream out;
  out.precision(4);
  out << value;
  return out.str();
}

}  // namespace

bool FilterOptions::Validate(std::string* error) const {
  if (!(kabsch_max_residual > 0.0)) {
    return ValidationError(error, "kabsch_max_residual", kabsch_max_residual,
                           "must be > 0");
  }
  if (!(ransac_confidence > 0.0 && ransac_confidence < 1.0)) {
    return ValidationError(error, "ransac_confidence", ransac_confidence,
                           "must be in (0, 1)");
  }
  if (ransac_max_iterations < 1) {
    return ValidationError(error, "ransac_max_iterations",
                           ransac_max_iterations, "must be >= 1");
  }
  if (min_num_matches < 3) {
    return ValidationError(error, "min_num_matches", min_num_matches,
                           "must be >= 3 (a rigid fit needs 3 points)");
  }
  if (!(max_condition_ratio > 1.0)) {
    return ValidationError(error, "max_condition_ratio", max_condition_ratio,
                           "must be > 1");
  }
  if (!(min_surface_area >= 0.0)) {
    return ValidationError(error, "min_surface_area", min_surface_area,
                           "must be >= 0");
  }
  if (!(dense_max_distance > 0.0)) {
    return ValidationError(error, "dense_max_distance", dense_max_distance,
                           "must be > 0");
  }
  if (!(dense_min_normal_dot >= -1.0 && dense_min_normal_dot <= 1.0)) {
    return ValidationError(error, "dense_min_normal_dot", dense_min_normal_dot,
                           "must be in [-1, 1]");
  }
  if (!(dense_max_color_diff > 0.0)) {
    return ValidationError(error, "dense_max_color_diff", dense_max_color_diff,
                           "must be > 0");
  }
  if (!(dense_max_error > 0.0)) {
    return ValidationError(error, "dense_max_error", dense_max_error,
                           "must be > 0");
  }
  if (!(dense_min_valid_fraction >= 0.0 && dense_min_valid_fraction <= 1.0)) {
    return ValidationError(error, "dense_min_valid_fraction",
                           dense_min_valid_fraction, "must be in [0, 1]");
  }
  if (!(dense_max_free_space_fraction >= 0.0 &&
        dense_max_free_space_fraction <= 1.0)) {
    return ValidationError(error, "dense_max_free_space_fraction",
                           dense_max_free_space_fraction, "must be in [0, 1]");
  }
  return true;
}

const char* FilterStageName(FilterStage stage) {
  switch (stage) {
    case FilterStage::kAccepted:
      return "accepted";
    case FilterStage::kMatching:
      return "matching";
    case FilterStage::kKabsch:
      return "kabsch";
    case FilterStage::kDegenerate:
      return "degenerate";
    case FilterStage::kSurfaceArea:
      return "surface_area";
    case FilterStage::kDenseVerify:
      return "dense_verify";
  }
  return "unknown";
}

std::vector<int> KabschRansac(const std::vector<Vector3d>& points_i,
                              const std::vector<Vector3d>& points_j,
                              const FilterOptions& options, uint64_t seed,
                              Pose3d* cam_i_from_cam_j, double* max_residual,
                              int* iterations) {
  const int n = static_cast<int>(points_i.size());
  CHECK_EQ(points_j.size(), points_i.size());
  *iterations = 0;
  *max_residual = 0.0;
  if (n < 3) return {};
  const double threshold = options.kabsch_max_residual;
  auto inliers_of = [&](const Pose3d& pose) {
    std::vector<int> inliers;
    for (int k = 0; k < n; ++k) {
      if ((pose * points_j[k] - points_i[k]).norm() < threshold) {
        inliers.push_back(k);
      }
    }
    return inliers;
  };

  std::mt19937_64 rng(seed);
  std::vector<int> best;
  int needed = options.ransac_max_iterations;
  const double log_failure = std::log(1.0 - options.ransac_confidence);
  int it = 0;
  for (; it < needed; ++it) {
    int s[3];
    s[0] = static_cast<int>(rng() % n);
    do {
      s[1] = static_cast<int>(rng() % n);
    } while (s[1] == s[0]);
    do {
      s[2] = static_cast<int>(rng() % n);
    } while (s[2] == s[0] || s[2] == s[1]);
    // A rigid motion keeps distances: skip samples that cannot be one.
    bool consistent = true;
    for (int a = 0; a < 3 && consistent; ++a) {
      const int b = (a + 1) % 3;
      const double di = (points_i[s[a]] - points_i[s[b]]).norm();
      const double dj = (points_j[s[a]] - points_j[s[b]]).norm();
      consistent = std::abs(di - dj) < 2.0 * threshold;
    }
    if (!consistent) continue;
    Pose3d pose;
    if (!FitSubset(points_i, points_j, {s[0], s[1], s[2]}, &pose)) continue;
    std::vector<int> inliers = inliers_of(pose);
    if (inliers.size() > best.size()) {
      best = std::move(inliers);
      const double w = static_cast<double>(best.size()) / n;
      const double all_good = w * w * w;
      if (all_good >= 1.0) {
        needed = it + 1;
      } else {
        const double k = log_failure / std::log(1.0 - all_good);
        needed = static_cast<int>(
            std::min<double>(options.ransac_max_iterations, std::ceil(k)));
      }
    }
  }
  *iterations = it;
  if (best.size() < 3) return {};

  // Local optimisation: refit on the inliers until the set is stable.
  Pose3d pose;
  for (int round = 0; round < 10; ++round) {
    if (!FitSubset(points_i, points_j, best, &pose)) return {};
    std::vector<int> refined = inliers_of(pose);
    if (refined == best || refined.size() < 3) break;
    best = std::move(refined);
  }
  // BundleFusion's criterion on the set itself: drop the worst match and
  // refit until every residual of the fit is below the threshold.
  while (best.size() >= 3) {
    if (!FitSubset(points_i, points_j, best, &pose)) return {};
    int worst = -1;
    double worst_residual = -1.0;
    for (size_t k = 0; k < best.size(); ++k) {
      const double r = (pose * points_j[best[k]] - points_i[best[k]]).norm();
      if (r > worst_residual) {
        worst_residual = r;
        worst = static_cast<int>(k);
      }
    }
    if (worst_residual < threshold) {
      *cam_i_from_cam_j = pose;
      *max_residual = worst_residual;
      return best;
    }
    best.erase(best.begin() + worst);
  }
  return {};
}

double ConditionRatio(const std::vector<Vector3d>& points) {
  if (points.size() < 3) return std::numeric_limits<double>::infinity();
  Vector3d mean;
  const Matrix3d cov = Covariance(points, &mean);
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(cov);
  const Vector3d ev = eig.eigenvalues();  // ascending
  if (!(ev(1) > 1e-12 * std::max(1.0, ev(2)))) {
    return std::numeric_limits<double>::infinity();
  }
  return ev(2) / ev(1);
}

double PrincipalPlaneArea(const std::vector<Vector3d>& points) {
  if (points.size() < 3) return 0.0;
  Vector3d mean;
  const Matrix3d cov = Covariance(points, &mean);
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(cov);
  const Vector3d axis_a = eig.eigenvectors().col(2);
  const Vector3d axis_b = eig.eigenvectors().col(1);
  double min_a = std::numeric_limits<double>::infinity();
  double max_a = -min_a;
  double min_b = min_a;
  double max_b = -min_a;
  for (const Vector3d& p : points) {
    const double a = axis_a.dot(p - mean);
    const double b = axis_b.dot(p - mean);
    min_a = std::min(min_a, a);
    max_a = std::max(max_a, a);
    min_b = std::min(min_b, b);
    max_b = std::max(max_b, b);
  }
  return (max_a - min_a) * (max_b - min_b);
}

DenseVerification VerifyDense(const DenseFrame& source,
                              const DenseFrame& target,
                              const Pose3d& target_from_source,
                              const FilterOptions& options) {
  DenseVerification out;
  const Matrix3d rotation = target_from_source.RotationMatrix();
  const bool use_normals = !source.normals.empty() && !target.normals.empty();
  const bool use_color = !source.intensity.empty() && !target.intensity.empty();
  double sum_sq = 0.0;
  for (int v = 0; v < source.height; ++v) {
    for (int u = 0; u < source.width; ++u) {
      const size_t index = source.Index(u, v);
      if (!source.HasValidDepth(index)) continue;
      if (use_normals && !source.HasValidNormal(index)) continue;
      ++out.num_valid;
      const Vector3d p = target_from_source * source.PointInCam(index);
      Vector2d pixel;
      if (!target.camera.Project(p, &pixel)) continue;
      size_t t_index;
      if (!target.NearestPixel(pixel.x(), pixel.y(), &t_index)) continue;
      if (!target.HasValidDepth(t_index)) continue;
      ++out.num_projected;
      if (p.z() < target.depth[t_index] - options.dense_max_distance) {
        ++out.num_free_space;
        continue;
      }
      const double distance = (target.PointInCam(t_index) - p).norm();
      if (!(distance <= options.dense_max_distance)) continue;
      if (use_normals) {
        if (!target.HasValidNormal(t_index)) continue;
        const double dot = (rotation * source.NormalInCam(index))
                               .dot(target.NormalInCam(t_index));
        if (!(dot >= options.dense_min_normal_dot)) continue;
      }
      if (use_color) {
        const float diff =
            std::abs(source.intensity[index] - target.intensity[t_index]);
        if (!(diff <= options.dense_max_color_diff)) continue;
      }
      ++out.num_consistent;
      sum_sq += distance * distance;
    }
  }
  if (out.num_valid > 0) {
    out.valid_fraction =
        static_cast<double>(out.num_consistent) / out.num_valid;
  }
  if (out.num_consistent > 0) {
    out.rms_distance = std::sqrt(sum_sq / out.num_consistent);
  }
  if (out.num_projected > 0) {
    out.free_space_fraction =
        static_cast<double>(out.num_free_space) / out.num_projected;
  }
  return out;
}

double MedianSampsonDistance(const Frame& frame_i, const Frame& frame_j,
                             const std::vector<Correspondence>& correspondences,
                             const Pose3d& cam_i_from_cam_j) {
  const Eigen::Matrix3d fundamental =
      FundamentalMatrix(frame_i.camera, cam_i_from_cam_j);
  std::vector<double> distances;
  distances.reserve(correspondences.size());
  for (const Correspondence& c : correspondences) {
    distances.push_back(SampsonDistance(
        fundamental, frame_i.keypoints[c.keypoint_i].pixel.cast<double>(),
        frame_j.keypoints[c.keypoint_j].pixel.cast<double>()));
    if (std::isnan(distances.back())) {
      return std::numeric_limits<double>::quiet_NaN();
    }
  }
  if (distances.empty()) return std::numeric_limits<double>::quiet_NaN();
  auto middle = distances.begin() + distances.size() / 2;
  std::nth_element(distances.begin(), middle, distances.end());
  return *middle;
}

PairCorrespondences FilterMatches(const Frame& frame_i, const Frame& frame_j,
                                  const std::vector<FeatureMatch>& raw_matches,
                                  const FilterOptions& options) {
  PairCorrespondences result;
  result.frame_i = frame_i.id;
  result.frame_j = frame_j.id;
  result.raw_matches = raw_matches;
  result.raw_accepted.assign(raw_matches.size(), false);
  const int n = static_cast<int>(raw_matches.size());
  result.counts.raw = n;
  auto reject = [&](FilterStage stage, const std::string& reason) {
    result.accepted = false;
    result.stage = stage;
    result.reason = reason;
    result.correspondences.clear();
    std::fill(result.raw_accepted.begin(), result.raw_accepted.end(), false);
    return result;
  };
  if (n < options.min_num_matches) {
    return reject(FilterStage::kMatching,
                  std::to_string(n) + " raw matches; need at least " +
                      std::to_string(options.min_num_matches));
  }

  std::vector<Vector3d> points_i(n);
  std::vector<Vector3d> points_j(n);
  for (int k = 0; k < n; ++k) {
    points_i[k] = frame_i.keypoints.at(raw_matches[k].index_i).point_in_cam;
    points_j[k] = frame_j.keypoints.at(raw_matches[k].index_j).point_in_cam;
  }

  // 1. Kabsch.
  const uint64_t seed = SplitMix64(
      options.ransac_seed ^
      SplitMix64(
          (static_cast<uint64_t>(static_cast<uint32_t>(frame_i.id)) << 32) |
          static_cast<uint32_t>(frame_j.id)));
  const std::vector<int> kept =
      KabschRansac(points_i, points_j, options, seed, &result.cam_i_from_cam_j,
                   &result.max_residual, &result.ransac_iterations);
  result.counts.kabsch = static_cast<int>(kept.size());
  if (kept.empty()) {
    return reject(FilterStage::kKabsch,
                  "no rigid set of >= 3 of " + std::to_string(n) +
                      " matches with max residual < " +
                      Num(options.kabsch_max_residual) + " m after " +
                      std::to_string(result.ransac_iterations) +
                      " RANSAC iterations");
  }
  for (const int k : kept) {
    Correspondence c;
    c.keypoint_i = raw_matches[k].index_i;
    c.keypoint_j = raw_matches[k].index_j;
    c.point_in_cam_i = points_i[k];
    c.point_in_cam_j = points_j[k];
    c.descriptor_distance = raw_matches[k].distance;
    result.correspondences.push_back(c);
  }

  // 2. Degenerate sets.
  std::vector<Vector3d> kept_i;
  std::vector<Vector3d> kept_j;
  for (const Correspondence& c : result.correspondences) {
    kept_i.push_back(c.point_in_cam_i);
    kept_j.push_back(c.point_in_cam_j);
  }
  result.condition_i = ConditionRatio(kept_i);
  result.condition_j = ConditionRatio(kept_j);
  if (static_cast<int>(kept.size()) < options.min_num_matches) {
    return reject(FilterStage::kDegenerate,
                  std::to_string(kept.size()) +
                      " matches fit one rigid motion; need at least " +
                      std::to_string(options.min_num_matches));
  }
  if (!(result.condition_i <= options.max_condition_ratio) ||
      !(result.condition_j <= options.max_condition_ratio)) {
    return reject(FilterStage::kDegenerate,
                  "eigenvalue ratio " + Num(result.condition_i) + " (frame " +
                      std::to_string(frame_i.id) + "), " +
                      Num(result.condition_j) + " (frame " +
                      std::to_string(frame_j.id) +
                      "); must be <= " + Num(options.max_condition_ratio));
  }
  result.counts.degenerate = result.counts.kabsch;

  // 3. Surface area.
  result.surface_area_i = PrincipalPlaneArea(kept_i);
  result.surface_area_j = PrincipalPlaneArea(kept_j);
  if (result.surface_area_i < options.min_surface_area &&
      result.surface_area_j < options.min_surface_area) {
    return reject(FilterStage::kSurfaceArea,
                  "matches span " + Num(result.surface_area_i) +
                      " m^2 (frame " + std::to_string(frame_i.id) + ") and " +
                      Num(result.surface_area_j) + " m^2 (frame " +
                      std::to_string(frame_j.id) + "); need " +
                      Num(options.min_surface_area) + " m^2 in one");
  }
  result.counts.surface_area = result.counts.degenerate;

  // 4. Dense verification, both directions; the worse one decides.
  if (options.dense_verification) {
    const DenseVerification j_to_i = VerifyDense(
        frame_j.dense, frame_i.dense, result.cam_i_from_cam_j, options);
    const DenseVerification i_to_j =
        VerifyDense(frame_i.dense, frame_j.dense,
                    result.cam_i_from_cam_j.Inverse(), options);
    const DenseVerification& worse_fraction =
        j_to_i.valid_fraction <= i_to_j.valid_fraction ? j_to_i : i_to_j;
    result.dense = worse_fraction;
    result.dense.rms_distance =
        std::max(j_to_i.rms_distance, i_to_j.rms_distance);
    const DenseVerification& worse_free_space =
        j_to_i.free_space_fraction >= i_to_j.free_space_fraction ? j_to_i
                                                                 : i_to_j;
    result.dense.num_projected = worse_free_space.num_projected;
    result.dense.num_free_space = worse_free_space.num_free_space;
    result.dense.free_space_fraction = worse_free_space.free_space_fraction;
    if (!(result.dense.valid_fraction >= options.dense_min_valid_fraction)) {
      return reject(
          FilterStage::kDenseVerify,
          "dense verification: " + std::to_string(result.dense.num_consistent) +
              " of " + std::to_string(result.dense.num_valid) +
              " pixels consistent (fraction " +
              Num(result.dense.valid_fraction) + "); need " +
              Num(options.dense_min_valid_fraction));
    }
    if (!(result.dense.rms_distance <= options.dense_max_error)) {
      return reject(
          FilterStage::kDenseVerify,
          "dense verification: RMS distance " + Num(result.dense.rms_distance) +
              " m; must be <= " + Num(options.dense_max_error) + " m");
    }
    if (!(result.dense.free_space_fraction <=
          options.dense_max_free_space_fraction)) {
      return reject(
          FilterStage::kDenseVerify,
          "dense verification: " + std::to_string(result.dense.num_free_space) +
              " of " + std::to_string(result.dense.num_projected) +
              " projected pixels lie in front of the surface the "
              "other camera saw (fraction " +
              Num(result.dense.free_space_fraction) +
              "); must be <= " + Num(options.dense_max_free_space_fraction));
    }
  }
  result.counts.dense_verify = result.counts.surface_area;

  result.epipolar_error = MedianSampsonDistance(
      frame_i, frame_j, result.correspondences, result.cam_i_from_cam_j);
  result.accepted = true;
  result.stage = FilterStage::kAccepted;
  for (const int k : kept) result.raw_accepted[k] = true;
  return result;
}

}  // namespace bundle
