// The iterations of one pyramid level: associate (association.h), then
// minimise the metric (icp_objective.h), until the increment falls below
// IcpOptions' step thresholds or the iterations run out.
//
// Fast path: a linear metric (point_to_plane, symmetric) without median
// rejection sums its normal equations while associating, in one parallel
// pass that stores no pairs. Both paths sum in the same order over the same
// fixed partition, so they give the same poses to the last bit
// (tests/libbundle/registration/icp_test.cc, FusedNormalEquationsMatch-
// StoredPairs).
#ifndef LIBBUNDLE_REGISTRATION_INTERNAL_LEVEL_ALIGNER_H_
#define LIBBUNDLE_REGISTRATION_INTERNAL_LEVEL_ALIGNER_H_

#include <memory>
#include <string>
#include <vector>

#include "libbundle/geometry/pose.h"
#include "libbundle/registration/association.h"
#include "libbundle/registration/icp_options.h"
#include "libbundle/registration/icp_summary.h"
#include "libbundle/registration/internal/icp_objective.h"
#include "libbundle/registration/internal/normal_equations.h"
#include "libbundle/registration/sampling.h"

namespace bundle {
namespace internal {

// What one level aligns; the aligner keeps no reference past a call.
struct LevelInput {
  const std::vector<IcpSample>* samples;
  const IcpTarget* target;
  int max_iterations;
};

// One per alignment: keeps references to `options` and scratch reused by
// every level.
class LevelAligner {
 public:
  explicit LevelAligner(const IcpOptions& options);

  // Runs up to in.max_iterations associations and updates of *T
  // (target_from_source), filling *summary. False with *failure when an
  // association keeps fewer than options.min_inliers pairs.
  bool RunLevel(const LevelInput& in, Pose3d* T, IcpLevelSummary* summary,
                std::string* failure);

  // A final association at T, for the summary: inliers and RMS residual.
  void Evaluate(const LevelInput& in, const Pose3d& T, int* inliers,
                double* rms);

 private:
  // One association: the normal equations when fused (rows moved to
  // `center`), else the stored pairs_; inliers and the RMS residual.
  struct Association {
    NormalEquations eq;
    Vector3d center = Vector3d::Zero();
    int inliers = 0;
    double rms = 0;
  };
  Association AssociateAt(const LevelInput& in, const Pose3d& T);

  // Whether an iteration gathers its normal equations while associating,
  // without storing the pairs (no median over all pairs, a linear metric).
  bool Fused() const;
  // Associates, rejects and sums in one pass (Fused()); the symmetric rows
  // already moved to the pairs' centre (*center).
  NormalEquations AssociateAndSum(const LevelInput& in, const Pose3d& T,
                                  Vector3d* center) const;
  // RMS residual of the valid stored pairs.
  double Rms(const std::vector<IcpPair>& pairs) const;

  const IcpOptions& options_;
  std::unique_ptr<IcpObjective> objective_;
  Associator associator_;
  std::vector<IcpPair> pairs_;  // scratch of the stored-pairs path
};

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_INTERNAL_LEVEL_ALIGNER_H_
