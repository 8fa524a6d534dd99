// Small helpers every registration module shares: the NaN of "no value",
// the work-block size of the parallel loops, and cv::Vec3f <-> Vector3d.
#ifndef LIBBUNDLE_REGISTRATION_INTERNAL_ICP_COMMON_H_
#define LIBBUNDLE_REGISTRATION_INTERNAL_ICP_COMMON_H_

#include <cmath>
#include <cstdint>
#include <limits>

#include <opencv2/core/matx.hpp>

#include "libbundle/geometry/eigen_types.h"

namespace bundle {
namespace internal {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Samples per block of ParallelForBlocks / ParallelReduce. The partition of
// the reductions (and so their summation order) depends on it: changing it
// changes results in the last bits.
inline constexpr int64_t kIcpBlockSize = 1024;

inline bool IsFinite(const cv::Vec3f& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
inline bool IsFinite(const Vector3d& v) { return v.allFinite(); }
inline Vector3d ToVector(const cv::Vec3f& v) {
  return Vector3d(v[0], v[1], v[2]);
}

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_INTERNAL_ICP_COMMON_H_
