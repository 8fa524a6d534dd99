// Small helpers the registration modules share: the NaN of "no value", the
// work-block size of the parallel loops, finite points. (The valid entries
// of vertex and normal maps are icp_frame.h's IsValidMapEntry.)
#ifndef LIBBUNDLE_REGISTRATION_INTERNAL_ICP_COMMON_H_
#define LIBBUNDLE_REGISTRATION_INTERNAL_ICP_COMMON_H_

#include <cmath>
#include <cstdint>
#include <limits>

#include "libbundle/geometry/eigen_types.h"

namespace bundle {
namespace internal {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Samples per block of ParallelForBlocks / ParallelReduce. The partition of
// the reductions (and so their summation order) depends on it: changing it
// changes results in the last bits.
inline constexpr int64_t kIcpBlockSize = 1024;

inline bool IsFinite(const Vector3d& v) { return v.allFinite(); }

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_INTERNAL_ICP_COMMON_H_
