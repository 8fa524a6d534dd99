// The metric an ICP iteration minimises over the pose, one class per
// IcpMetric (the energies are in registration/icp.h):
//   PointToPointObjective    closed form (point_to_point.h)
//   PointToPlaneObjective    one Gauss-Newton step (point_to_plane.h)
//   PointToPlaneLmObjective  damped steps on SE(3) (point_to_plane_lm.h)
//   SymmetricObjective       rotate-halfway Gauss-Newton step (symmetric.h)
// The two whose normal equations are a plain sum over pairs derive from
// LinearObjective: the aligner can then sum the rows while associating
// instead of storing the pairs (the fused fast path of internal/
// level_aligner.h).
#ifndef LIBBUNDLE_REGISTRATION_INTERNAL_ICP_OBJECTIVE_H_
#define LIBBUNDLE_REGISTRATION_INTERNAL_ICP_OBJECTIVE_H_

#include <memory>
#include <vector>

#include "libbundle/geometry/eigen_types.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/registration/association.h"
#include "libbundle/registration/icp_options.h"
#include "libbundle/registration/icp_summary.h"
#include "libbundle/registration/internal/normal_equations.h"

namespace bundle {
namespace internal {

class LinearObjective;

class IcpObjective {
 public:
  virtual ~IcpObjective() = default;

  // The increment that minimises the metric over the valid `pairs`
  // (associated at target_from_source); the caller applies it on the left,
  // T <- increment * T. Sets summary->eigenvalue_ratio (and the degenerate
  // directions where the metric has them). False when no step can be made.
  virtual bool Step(const std::vector<IcpPair>& pairs,
                    const Pose3d& target_from_source, Pose3d* increment,
                    IcpLevelSummary* summary) = 0;

  // Whether the RMS the summaries report is the point distance |T p - q|
  // (else the point-to-plane distance n_q . (T p - q)).
  virtual bool RmsIsPointDistance() const { return false; }

  // This objective when its normal equations are a sum over pairs.
  virtual const LinearObjective* AsLinear() const { return nullptr; }
};

// A metric linearised into one 6x6 system per association.
class LinearObjective : public IcpObjective {
 public:
  bool Step(const std::vector<IcpPair>& pairs, const Pose3d& target_from_source,
            Pose3d* increment, IcpLevelSummary* summary) final;
  const LinearObjective* AsLinear() const final { return this; }

  // Adds the rows of one pair. Always inlined (as AddPairRows): the body of
  // the fused loop.
  [[gnu::always_inline]] void AddRows(const IcpPair& pair,
                                      NormalEquations* eq) const {
    AddPairRows(pair, symmetric_, color_weight_, eq);
  }
  // Moves the summed and mirrored rows to the point the increment is
  // linearised about, and returns that point.
  virtual Vector3d Center(NormalEquations* eq) const = 0;
  // The increment of the system (truncated solve; sets the summary's
  // eigenvalue ratio and degenerate directions).
  Pose3d Solve(const NormalEquations& eq, const Vector3d& center,
               IcpLevelSummary* summary) const;

 protected:
  // symmetric: the rows of AddPairRows (the symmetric or the point-to-plane
  // residual).
  LinearObjective(const IcpOptions& options, bool symmetric);
  // The pose of a solution x of the system linearised about `center`.
  virtual Pose3d Increment(const Vector6d& x, const Vector3d& center) const = 0;

 private:
  bool symmetric_;
  double color_weight_;
  double degenerate_eigenvalue_ratio_;
  int num_threads_;
};

// The objective of options.metric. Keeps no reference to options.
std::unique_ptr<IcpObjective> MakeIcpObjective(const IcpOptions& options);

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_INTERNAL_ICP_OBJECTIVE_H_
