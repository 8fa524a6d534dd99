#include "libbundle/registration/internal/point_to_point.h"

#include <cmath>

#include "libbundle/geometry/alignment.h"

namespace bundle {
namespace internal {

bool PointToPointObjective::Step(const std::vector<IcpPair>& pairs,
                                 const Pose3d& target_from_source,
                                 Pose3d* increment, IcpLevelSummary* summary) {
  std::vector<Vector3d> source, target;
  for (const IcpPair& pair : pairs) {
    if (!pair.valid) continue;
    source.push_back(pair.p);
    target.push_back(
        on_surface_
            ? Vector3d(pair.p - pair.n_q * (pair.p - pair.q).dot(pair.n_q))
            : pair.q);
  }
  Similarity similarity;
  AlignmentStats stats;
  if (!AlignPoints(source, target, nullptr, false, &similarity, &stats)) {
    return false;
  }
  summary->eigenvalue_ratio =
      std::isfinite(stats.condition) && stats.condition > 0
          ? 1.0 / stats.condition
          : 0.0;
  *increment = similarity.target_from_source;
  return true;
}

}  // namespace internal
}  // namespace bundle
