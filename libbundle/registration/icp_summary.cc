#include "libbundle/registration/icp_summary.h"

namespace bundle {

const char* IcpTerminationName(IcpTermination termination) {
  switch (termination) {
    case IcpTermination::kConverged:
      return "converged";
    case IcpTermination::kMaxIterations:
      return "max_iterations";
    case IcpTermination::kTooFewInliers:
      return "too_few_inliers";
    case IcpTermination::kNoSamples:
      return "no_samples";
  }
  return "?";
}

}  // namespace bundle
