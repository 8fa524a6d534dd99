#include "libbundle/registration/internal/level_aligner.h"

#include <cmath>
#include <sstream>

#include "libbundle/registration/internal/icp_common.h"
#include "libbundle/util/parallel_for.h"

namespace bundle {
namespace internal {

LevelAligner::LevelAligner(const IcpOptions& options)
    : options_(options),
      objective_(MakeIcpObjective(options)),
      associator_(options) {}

bool LevelAligner::Fused() const {
  return options_.median_rejection_factor == 0 &&
         objective_->AsLinear() != nullptr;
}

NormalEquations LevelAligner::AssociateAndSum(const LevelInput& in,
                                              const Pose3d& T,
                                              Vector3d* center) const {
  const std::vector<IcpSample>& samples = *in.samples;
  const Eigen::Matrix3d R = T.RotationMatrix();
  const Vector3d t = T.translation();
  const LinearObjective& linear = *objective_->AsLinear();
  auto run = [&](const auto& target) {
    return ParallelReduce(
        0, static_cast<int64_t>(samples.size()), kIcpBlockSize,
        options_.num_threads, NormalEquations(),
        [&](int64_t begin, int64_t end) {
          NormalEquations part;
          IcpPair pair;
          for (int64_t i = begin; i < end; ++i) {
            if (associator_.Match(samples[i], target, R, t, &pair)) {
              linear.AddRows(pair, &part);
            }
          }
          return part;
        },
        [](NormalEquations a, const NormalEquations& b) {
          a += b;
          return a;
        });
  };
  const ProjectiveTarget* projective = in.target->AsProjective();
  NormalEquations eq =
      projective != nullptr ? run(*projective) : run(*in.target);
  Symmetrize(&eq);
  *center = linear.Center(&eq);
  return eq;
}

double LevelAligner::Rms(const std::vector<IcpPair>& pairs) const {
  const bool point_distance = objective_->RmsIsPointDistance();
  double sum = 0;
  int64_t n = 0;
  for (const IcpPair& pair : pairs) {
    if (!pair.valid) continue;
    const double r =
        point_distance ? pair.distance : (pair.p - pair.q).dot(pair.n_q);
    sum += r * r;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

LevelAligner::Association LevelAligner::AssociateAt(const LevelInput& in,
                                                    const Pose3d& T) {
  Association a;
  if (Fused()) {
    a.eq = AssociateAndSum(in, T, &a.center);
    a.inliers = static_cast<int>(a.eq.count);
    a.rms = a.inliers > 0 ? std::sqrt(a.eq.geometric_sq / a.inliers) : 0.0;
  } else {
    a.inliers = associator_.Associate(*in.samples, *in.target, T, &pairs_);
    a.rms = Rms(pairs_);
  }
  return a;
}

bool LevelAligner::RunLevel(const LevelInput& in, Pose3d* T,
                            IcpLevelSummary* summary, std::string* failure) {
  summary->num_samples = static_cast<int>(in.samples->size());
  for (int iteration = 0; iteration < in.max_iterations; ++iteration) {
    const Association a = AssociateAt(in, *T);
    summary->iterations = iteration + 1;
    summary->num_inliers = a.inliers;
    if (iteration == 0) summary->initial_rms = a.rms;
    summary->final_rms = a.rms;
    if (a.inliers < options_.min_inliers) {
      std::ostringstream out;
      out << "level " << summary->level << " iteration " << iteration << ": "
          << a.inliers << " inlier pairs of " << summary->num_samples
          << " samples < icp.min_inliers = " << options_.min_inliers;
      *failure = out.str();
      return false;
    }
    Pose3d increment;
    if (Fused()) {
      increment = objective_->AsLinear()->Solve(a.eq, a.center, summary);
    } else if (!objective_->Step(pairs_, *T, &increment, summary)) {
      summary->converged = true;  // degenerate: no further step possible
      return true;
    }
    *T = increment * *T;
    T->rotation().normalize();
    if (RotationAngle(increment) < options_.min_rotation_step &&
        increment.translation().norm() < options_.min_translation_step) {
      summary->converged = true;
      return true;
    }
  }
  return true;
}

void LevelAligner::Evaluate(const LevelInput& in, const Pose3d& T, int* inliers,
                            double* rms) {
  const Association a = AssociateAt(in, T);
  *inliers = a.inliers;
  *rms = a.rms;
}

}  // namespace internal
}  // namespace bundle
