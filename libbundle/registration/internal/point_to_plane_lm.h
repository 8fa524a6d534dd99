// point_to_plane_lm: the point-to-plane energy sum (n_q . (T p - q))^2
// minimised on SE(3) by Levenberg-Marquardt over the fixed pairs of one
// association: up to IcpOptions::lm_steps_per_iteration damped steps with
// the exact update T <- Exp(x) * T, damping lambda * diag(H) from
// lm_initial_lambda, divided by 10 on an accepted step and multiplied by 10
// on a rejected one.
#ifndef LIBBUNDLE_REGISTRATION_INTERNAL_POINT_TO_PLANE_LM_H_
#define LIBBUNDLE_REGISTRATION_INTERNAL_POINT_TO_PLANE_LM_H_

#include "libbundle/registration/internal/icp_objective.h"

namespace bundle {
namespace internal {

class PointToPlaneLmObjective final : public IcpObjective {
 public:
  explicit PointToPlaneLmObjective(const IcpOptions& options);

  // Always makes a step (the identity when no damped step lowers the cost).
  bool Step(const std::vector<IcpPair>& pairs, const Pose3d& target_from_source,
            Pose3d* increment, IcpLevelSummary* summary) override;

 private:
  int steps_;
  double initial_lambda_;
  double min_rotation_step_;
  double min_translation_step_;
  double degenerate_eigenvalue_ratio_;
  int num_threads_;
  std::vector<IcpPair> work_;  // scratch: the pairs moved by each step
};

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_INTERNAL_POINT_TO_PLANE_LM_H_
