#include "libbundle/registration/association.h"

#include <algorithm>

#include <flann/flann.hpp>

#include "libbundle/registration/internal/icp_common.h"
#include "libbundle/util/parallel_for.h"

namespace bundle {

struct NearestNeighborTarget::Index {
  explicit Index(const IcpPointCloud& cloud) : data(3 * cloud.points.size()) {
    for (size_t i = 0; i < cloud.points.size(); ++i) {
      for (int k = 0; k < 3; ++k) data[3 * i + k] = cloud.points[i][k];
    }
    const flann::Matrix<float> matrix(data.data(), cloud.points.size(), 3);
    tree = std::make_unique<Tree>(matrix, flann::KDTreeSingleIndexParams(15));
    tree->buildIndex();
  }

  using Tree = flann::KDTreeSingleIndex<flann::L2_Simple<float>>;
  std::vector<float> data;  // the points, row-major (the tree's storage)
  std::unique_ptr<Tree> tree;
};

NearestNeighborTarget::NearestNeighborTarget(const IcpPointCloud& cloud)
    : cloud_(cloud), index_(std::make_unique<Index>(cloud)) {}

NearestNeighborTarget::~NearestNeighborTarget() = default;

bool NearestNeighborTarget::Find(const Vector3d& p, Vector3d* q,
                                 Vector3d* n_q) const {
  const float query[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z())};
  flann::KNNSimpleResultSet<float> result(1);
  index_->tree->findNeighbors(result, query, flann::SearchParams(-1, 0.0f));
  if (result.size() == 0) return false;
  size_t index = 0;
  float distance = 0;
  result.copy(&index, &distance, 1);
  *q = cloud_.points[index];
  *n_q = cloud_.normals[index];
  return true;
}

Associator::Associator(const IcpOptions& options)
    : options_(options),
      cos_max_angle_(std::cos(options.max_normal_angle_deg * M_PI / 180.0)),
      check_color_(options.max_color_difference < 1.0),
      angle_check_(options.max_normal_angle_deg < 180.0),
      use_color_(options.color_weight > 0) {}

int Associator::Associate(const std::vector<IcpSample>& samples,
                          const IcpTarget& target,
                          const Pose3d& target_from_source,
                          std::vector<IcpPair>* pairs) {
  pairs->resize(samples.size());
  const Eigen::Matrix3d R = target_from_source.RotationMatrix();
  const Vector3d t = target_from_source.translation();
  auto run = [&](const auto& any_target) {
    ParallelForBlocks(0, static_cast<int64_t>(samples.size()),
                      internal::kIcpBlockSize, options_.num_threads,
                      [&](int64_t begin, int64_t end, int64_t) {
                        for (int64_t i = begin; i < end; ++i) {
                          Match(samples[i], any_target, R, t, &(*pairs)[i]);
                        }
                      });
  };
  if (const ProjectiveTarget* projective = target.AsProjective()) {
    run(*projective);
  } else {
    run(target);
  }
  return RejectByMedian(pairs);
}

int Associator::RejectByMedian(std::vector<IcpPair>* pairs) {
  std::vector<double>& distances = distances_;
  distances.clear();
  for (const IcpPair& pair : *pairs) {
    if (pair.valid) distances.push_back(pair.distance);
  }
  if (options_.median_rejection_factor > 0 && !distances.empty()) {
    const size_t mid = distances.size() / 2;
    std::nth_element(distances.begin(), distances.begin() + mid,
                     distances.end());
    const double limit = options_.median_rejection_factor * distances[mid];
    int kept = 0;
    for (IcpPair& pair : *pairs) {
      if (pair.valid && pair.distance > limit) pair.valid = false;
      kept += pair.valid ? 1 : 0;
    }
    return kept;
  }
  return static_cast<int>(distances.size());
}

}  // namespace bundle
