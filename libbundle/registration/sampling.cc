#include "libbundle/registration/sampling.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include <glog/logging.h>
#include <Eigen/Eigenvalues>

#include "libbundle/registration/internal/icp_common.h"
#include "libbundle/registration/internal/level_points.h"

namespace bundle {
namespace {

using internal::IsFinite;

// The indices of the points with a finite point and normal.
std::vector<int> ValidIndices(const std::vector<Vector3d>& points,
                              const std::vector<Vector3d>& normals) {
  std::vector<int> valid;
  valid.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (IsFinite(points[i]) && IsFinite(normals[i])) {
      valid.push_back(static_cast<int>(i));
    }
  }
  return valid;
}

// Gelfand's normalisation: the centroid c of the points at `indices` (not
// empty) and their mean distance L from it (at least 1e-9).
void CentroidAndScale(const std::vector<Vector3d>& points,
                      const std::vector<int>& indices, Vector3d* center,
                      double* scale) {
  const int n = static_cast<int>(indices.size());
  Vector3d c = Vector3d::Zero();
  for (int i : indices) c += points[i];
  c /= n;
  double sum = 0;
  for (int i : indices) sum += (points[i] - c).norm();
  *center = c;
  *scale = std::max(sum / n, 1e-9);
}

// v = ((p - c) x n / L, n): the constraint a point puts on a small motion.
Vector6d ConstraintVector(const Vector3d& point, const Vector3d& normal,
                          const Vector3d& center, double scale) {
  Vector6d v;
  v.head<3>() = (point - center).cross(normal) / scale;
  v.tail<3>() = normal;
  return v;
}

// A regular pixel grid (every k-th candidate without pixels).
std::vector<int> UniformSamples(const std::vector<int>& candidates,
                                const std::vector<Eigen::Vector2i>& pixels,
                                int budget) {
  const int n = static_cast<int>(candidates.size());
  std::vector<int> chosen;
  if (!pixels.empty()) {
    const int stride = std::max(1, static_cast<int>(std::lround(std::sqrt(
                                       static_cast<double>(n) / budget))));
    for (int i : candidates) {
      if (pixels[i].x() % stride == 0 && pixels[i].y() % stride == 0) {
        chosen.push_back(i);
      }
    }
  } else {
    const double step = static_cast<double>(n) / budget;
    for (int k = 0; k < budget; ++k) {
      chosen.push_back(candidates[static_cast<int>(k * step)]);
    }
  }
  return chosen;
}

// `budget` candidates by a partial Fisher-Yates shuffle.
std::vector<int> RandomSamples(const std::vector<int>& candidates, int budget,
                               uint32_t seed) {
  const int n = static_cast<int>(candidates.size());
  std::mt19937 rng(seed);
  std::vector<int> pool = candidates;
  for (int k = 0; k < budget; ++k) {
    std::uniform_int_distribution<int> pick(k, n - 1);
    std::swap(pool[k], pool[pick(rng)]);
  }
  return std::vector<int>(pool.begin(), pool.begin() + budget);
}

// Round robin over shuffled bins of the normal sphere: polar angle in 2B,
// azimuth in 4B steps (B per quarter circle).
std::vector<int> NormalSpaceSamples(const std::vector<int>& candidates,
                                    const std::vector<Vector3d>& normals,
                                    int budget, int B, uint32_t seed) {
  std::vector<std::vector<int>> bins(2 * B * 4 * B);
  for (int i : candidates) {
    const Vector3d& nrm = normals[i];
    const double theta = std::acos(std::clamp(nrm.z(), -1.0, 1.0));
    const double phi = std::atan2(nrm.y(), nrm.x()) + M_PI;
    const int bt = std::min(2 * B - 1, static_cast<int>(theta / M_PI * 2 * B));
    const int bp =
        std::min(4 * B - 1, static_cast<int>(phi / (2 * M_PI) * 4 * B));
    bins[bt * 4 * B + bp].push_back(i);
  }
  std::mt19937 rng(seed);
  for (std::vector<int>& bin : bins) std::shuffle(bin.begin(), bin.end(), rng);
  std::vector<int> chosen;
  std::vector<size_t> next(bins.size(), 0);
  while (static_cast<int>(chosen.size()) < budget) {
    for (size_t b = 0; b < bins.size(); ++b) {
      if (next[b] < bins[b].size() &&
          static_cast<int>(chosen.size()) < budget) {
        chosen.push_back(bins[b][next[b]++]);
      }
    }
  }
  return chosen;
}

// Gelfand's greedy balances the samples' constraints over the eigenvectors
// of the full covariance. With coupled constraints (a groove's slanted
// normals feed x and z together) that basis lets a direction starve, so here
// the basis is re-derived from the selected samples' own covariance every
// round: each round adds the unselected points that constrain its weakest
// direction most.
std::vector<int> StableSamples(const std::vector<int>& candidates,
                               const std::vector<Vector3d>& points,
                               const std::vector<Vector3d>& normals,
                               int budget) {
  const int n = static_cast<int>(candidates.size());
  Vector3d center;
  double scale;
  CentroidAndScale(points, candidates, &center, &scale);
  std::vector<Vector6d> v(n);
  for (int k = 0; k < n; ++k) {
    const int i = candidates[k];
    v[k] = ConstraintVector(points[i], normals[i], center, scale);
  }
  Matrix6d C = Matrix6d::Zero();
  for (const Vector6d& vk : v) C += vk * vk.transpose();
  Matrix6d selected = 1e-9 * C;
  std::vector<int> chosen;
  std::vector<char> taken(n, 0);
  const int rounds = std::min(budget, 32);
  std::vector<std::pair<double, int>> ranked(n);
  for (int round = 0; round < rounds; ++round) {
    const int want =
        budget * (round + 1) / rounds - static_cast<int>(chosen.size());
    if (want <= 0) continue;
    Eigen::SelfAdjointEigenSolver<Matrix6d> solver(selected);
    const Vector6d weakest = solver.eigenvectors().col(0);
    int m = 0;
    for (int k = 0; k < n; ++k) {
      if (!taken[k]) ranked[m++] = {-std::abs(v[k].dot(weakest)), k};
    }
    const int take = std::min(want, m);
    std::partial_sort(ranked.begin(), ranked.begin() + take,
                      ranked.begin() + m);
    for (int j = 0; j < take; ++j) {
      const int k = ranked[j].second;
      taken[k] = 1;
      selected += v[k] * v[k].transpose();
      chosen.push_back(candidates[k]);
    }
  }
  return chosen;
}

std::vector<IcpSample> MakeSamples(const std::vector<Vector3d>& points,
                                   const std::vector<Vector3d>& normals,
                                   const std::vector<double>* intensities,
                                   const std::vector<int>& indices) {
  std::vector<IcpSample> samples;
  samples.reserve(indices.size());
  for (int i : indices) {
    IcpSample s;
    s.point = points[i];
    s.normal = normals[i];
    if (intensities != nullptr) s.intensity = (*intensities)[i];
    samples.push_back(s);
  }
  return samples;
}

// Every valid point of a level, straight from the maps (SelectSamples' kAll
// without the point lists).
std::vector<IcpSample> AllSamples(const IcpLevel& level, bool with_intensity) {
  std::vector<IcpSample> samples;
  samples.reserve(level.vertices.total());
  const bool intensity = with_intensity && !level.intensity.empty();
  for (int v = 0; v < level.vertices.rows; ++v) {
    const cv::Vec3f* vrow = level.vertices.ptr<cv::Vec3f>(v);
    const cv::Vec3f* nrow = level.normals.ptr<cv::Vec3f>(v);
    const float* irow = intensity ? level.intensity.ptr<float>(v) : nullptr;
    for (int u = 0; u < level.vertices.cols; ++u) {
      if (!IsValidMapEntry(vrow[u]) || !IsValidMapEntry(nrow[u])) continue;
      IcpSample s;
      s.point = MapEntryToVector(vrow[u]);
      s.normal = MapEntryToVector(nrow[u]);
      if (irow != nullptr) s.intensity = irow[u];
      samples.push_back(s);
    }
  }
  return samples;
}

}  // namespace

std::vector<int> SelectSamples(const std::vector<Vector3d>& points,
                               const std::vector<Vector3d>& normals,
                               const std::vector<Eigen::Vector2i>& pixels,
                               const IcpOptions& options) {
  CHECK_EQ(points.size(), normals.size());
  CHECK(pixels.empty() || pixels.size() == points.size());
  const std::vector<int> candidates = ValidIndices(points, normals);
  const int n = static_cast<int>(candidates.size());
  const int budget = options.num_samples;
  if (options.sampling == IcpSampling::kAll || n <= budget) return candidates;
  std::vector<int> chosen;
  switch (options.sampling) {
    case IcpSampling::kAll:
      break;
    case IcpSampling::kUniform:
      chosen = UniformSamples(candidates, pixels, budget);
      break;
    case IcpSampling::kRandom:
      chosen = RandomSamples(candidates, budget, options.random_seed);
      break;
    case IcpSampling::kNormalSpace:
      chosen =
          NormalSpaceSamples(candidates, normals, budget,
                             options.normal_space_bins, options.random_seed);
      break;
    case IcpSampling::kStable:
      chosen = StableSamples(candidates, points, normals, budget);
      break;
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

std::vector<IcpSample> SampleLevel(const IcpLevel& level,
                                   const IcpOptions& options,
                                   bool with_intensity) {
  if (options.sampling == IcpSampling::kAll) {
    return AllSamples(level, with_intensity);
  }
  std::vector<Vector3d> points, normals;
  std::vector<Eigen::Vector2i> pixels;
  std::vector<double> intensities;
  internal::CollectLevel(level, &points, &normals, &pixels,
                         with_intensity ? &intensities : nullptr);
  const std::vector<int> indices =
      SelectSamples(points, normals, pixels, options);
  return MakeSamples(points, normals, with_intensity ? &intensities : nullptr,
                     indices);
}

std::vector<IcpSample> SampleCloud(const IcpPointCloud& cloud,
                                   const IcpOptions& options) {
  const std::vector<int> indices =
      SelectSamples(cloud.points, cloud.normals, {}, options);
  return MakeSamples(cloud.points, cloud.normals, nullptr, indices);
}

Matrix6d ConstraintCovariance(const std::vector<Vector3d>& points,
                              const std::vector<Vector3d>& normals,
                              const std::vector<int>& indices) {
  Matrix6d C = Matrix6d::Zero();
  const std::vector<int> valid = ValidIndices(points, normals);
  if (valid.empty()) return C;
  Vector3d center;
  double scale;
  CentroidAndScale(points, valid, &center, &scale);
  for (int i : indices) {
    const Vector6d v = ConstraintVector(points[i], normals[i], center, scale);
    C += v * v.transpose();
  }
  return C;
}

}  // namespace bundle
