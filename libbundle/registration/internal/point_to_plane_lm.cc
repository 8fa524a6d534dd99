#include "libbundle/registration/internal/point_to_plane_lm.h"

#include <algorithm>

namespace bundle {
namespace internal {
namespace {

// The point-to-plane cost of the valid pairs with the source moved by T.
double PlaneCost(const std::vector<IcpPair>& pairs, const Pose3d& T) {
  double cost = 0;
  for (const IcpPair& pair : pairs) {
    if (!pair.valid) continue;
    const double r = (T * pair.source_point - pair.q).dot(pair.n_q);
    cost += r * r;
  }
  return cost;
}

}  // namespace

PointToPlaneLmObjective::PointToPlaneLmObjective(const IcpOptions& options)
    : steps_(options.lm_steps_per_iteration),
      initial_lambda_(options.lm_initial_lambda),
      min_rotation_step_(options.min_rotation_step),
      min_translation_step_(options.min_translation_step),
      degenerate_eigenvalue_ratio_(options.degenerate_eigenvalue_ratio),
      num_threads_(options.num_threads) {}

bool PointToPlaneLmObjective::Step(const std::vector<IcpPair>& pairs,
                                   const Pose3d& target_from_source,
                                   Pose3d* increment,
                                   IcpLevelSummary* summary) {
  const Pose3d start = target_from_source;
  Pose3d current = target_from_source;
  std::vector<IcpPair>& work = work_;
  work = pairs;
  double cost = PlaneCost(work, current);
  double lambda = initial_lambda_;
  for (int step = 0; step < steps_; ++step) {
    for (IcpPair& pair : work) {
      if (pair.valid) pair.p = current * pair.source_point;
    }
    const NormalEquations eq = SumPairRows(work, false, 0.0, num_threads_);
    Matrix6d damped = eq.H;
    damped.diagonal() += lambda * eq.H.diagonal();
    const Vector6d x = SolveTruncated(
        damped, eq.b, degenerate_eigenvalue_ratio_, &summary->eigenvalue_ratio,
        &summary->num_degenerate_directions);
    const Pose3d candidate = Pose3d::Exp(x) * current;
    const double candidate_cost = PlaneCost(work, candidate);
    if (candidate_cost < cost) {
      current = candidate;
      cost = candidate_cost;
      lambda = std::max(lambda / 10.0, 1e-12);
      if (x.head<3>().norm() < min_rotation_step_ &&
          x.tail<3>().norm() < min_translation_step_) {
        break;
      }
    } else {
      lambda *= 10.0;
    }
  }
  *increment = current * start.Inverse();
  return true;
}

}  // namespace internal
}  // namespace bundle
