// What an alignment (libbundle/registration/icp.h) did: per level and
// overall, with a termination type that says whether the pose is usable and
// a one-line message with the numbers (Ceres' Solver::Summary style).
#ifndef LIBBUNDLE_REGISTRATION_ICP_SUMMARY_H_
#define LIBBUNDLE_REGISTRATION_ICP_SUMMARY_H_

#include <string>
#include <vector>

namespace bundle {

enum class IcpTermination {
  kConverged,      // the last level's increment fell below the steps
  kMaxIterations,  // the iterations ran out (the pose is still usable)
  kTooFewInliers,  // failed: fewer than min_inliers pairs
  kNoSamples,      // failed: the source has no valid point
};
const char* IcpTerminationName(IcpTermination termination);

struct IcpLevelSummary {
  int level = 0;
  int width = 0;  // image size of the level (0 for point clouds)
  int height = 0;
  int num_samples = 0;  // selected source points
  int iterations = 0;   // associations made
  int num_inliers = 0;  // pairs kept at the last association
  // RMS residual at the first / last association, metres: the point-to-
  // plane distance n_q . (T p - q) (for point_to_point without
  // point_to_point_on_surface: the point distance |T p - q|).
  double initial_rms = 0;
  double final_rms = 0;
  bool converged = false;  // stopped by the step thresholds
  // Smallest / largest eigenvalue of the last 6x6 system (0: degenerate).
  double eigenvalue_ratio = 0;
  int num_degenerate_directions = 0;  // not updated at the last step
};

struct IcpSummary {
  std::vector<IcpLevelSummary> levels;  // in the order run (coarsest first)
  int total_iterations = 0;
  // After the last update: RMS metric residual (metres) and inliers of a
  // final association at level 0.
  double final_rms = 0;
  int num_inliers = 0;
  IcpTermination termination = IcpTermination::kMaxIterations;
  std::string message;  // one line with the numbers
  double seconds = 0;

  // The pose is usable (converged or ran out of iterations).
  bool usable() const {
    return termination == IcpTermination::kConverged ||
           termination == IcpTermination::kMaxIterations;
  }
};

}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_ICP_SUMMARY_H_
