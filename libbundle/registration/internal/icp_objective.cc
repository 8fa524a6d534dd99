#include "libbundle/registration/internal/icp_objective.h"

#include <glog/logging.h>

#include "libbundle/registration/internal/point_to_plane.h"
#include "libbundle/registration/internal/point_to_plane_lm.h"
#include "libbundle/registration/internal/point_to_point.h"
#include "libbundle/registration/internal/symmetric.h"

namespace bundle {
namespace internal {

LinearObjective::LinearObjective(const IcpOptions& options, bool symmetric)
    : symmetric_(symmetric),
      color_weight_(options.color_weight),
      degenerate_eigenvalue_ratio_(options.degenerate_eigenvalue_ratio),
      num_threads_(options.num_threads) {}

bool LinearObjective::Step(const std::vector<IcpPair>& pairs,
                           const Pose3d& target_from_source, Pose3d* increment,
                           IcpLevelSummary* summary) {
  NormalEquations eq =
      SumPairRows(pairs, symmetric_, color_weight_, num_threads_);
  const Vector3d center = Center(&eq);
  *increment = Solve(eq, center, summary);
  return true;
}

Pose3d LinearObjective::Solve(const NormalEquations& eq, const Vector3d& center,
                              IcpLevelSummary* summary) const {
  const Vector6d x = SolveTruncated(eq.H, eq.b, degenerate_eigenvalue_ratio_,
                                    &summary->eigenvalue_ratio,
                                    &summary->num_degenerate_directions);
  return Increment(x, center);
}

std::unique_ptr<IcpObjective> MakeIcpObjective(const IcpOptions& options) {
  switch (options.metric) {
    case IcpMetric::kPointToPoint:
      return std::make_unique<PointToPointObjective>(options);
    case IcpMetric::kPointToPlane:
      return std::make_unique<PointToPlaneObjective>(options);
    case IcpMetric::kPointToPlaneLm:
      return std::make_unique<PointToPlaneLmObjective>(options);
    case IcpMetric::kSymmetric:
      return std::make_unique<SymmetricObjective>(options);
  }
  LOG(FATAL) << "unknown IcpMetric " << static_cast<int>(options.metric);
  return nullptr;
}

}  // namespace internal
}  // namespace bundle
