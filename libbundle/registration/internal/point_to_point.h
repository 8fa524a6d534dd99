// point_to_point: sum |T p - q|^2 in closed form (Horn / Kabsch through
// AlignPoints, libbundle/geometry/alignment.h). With
// IcpOptions::point_to_point_on_surface q is Besl & McKay's closest point of
// the target *surface* ("A method for registration of 3-D shapes", PAMI
// 1992): the foot of p on the target's tangent plane at its partner.
#ifndef LIBBUNDLE_REGISTRATION_INTERNAL_POINT_TO_POINT_H_
#define LIBBUNDLE_REGISTRATION_INTERNAL_POINT_TO_POINT_H_

#include "libbundle/registration/internal/icp_objective.h"

namespace bundle {
namespace internal {

class PointToPointObjective final : public IcpObjective {
 public:
  explicit PointToPointObjective(const IcpOptions& options)
      : on_surface_(options.point_to_point_on_surface) {}

  // The rigid alignment of the pairs' p onto their (surface) partners;
  // summary->eigenvalue_ratio is 1 / its condition. False when AlignPoints
  // fails (too few or degenerate pairs).
  bool Step(const std::vector<IcpPair>& pairs, const Pose3d& target_from_source,
            Pose3d* increment, IcpLevelSummary* summary) override;
  bool RmsIsPointDistance() const override { return !on_surface_; }

 private:
  bool on_surface_;
};

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_INTERNAL_POINT_TO_POINT_H_
