// Fixed-width SIMD lanes for the TSDF kernels (voxel_update.cc,
// band_cells.cc), written with the GCC/Clang vector extensions: arithmetic,
// comparisons and selects apply per lane with the same IEEE operations as
// the scalar expression, so a kernel gives the same bits on every ISA the
// compiler targets (two SSE2 halves or one AVX2 register). Comparisons give
// -1 (true) or 0 per lane. Private to libbundle/tsdf.
#ifndef LIBBUNDLE_TSDF_INTERNAL_LANES_H_
#define LIBBUNDLE_TSDF_INTERNAL_LANES_H_

#include <cstdint>

namespace bundle {
namespace internal {

using Float8 = float __attribute__((vector_size(32)));
using Int8 = int32_t __attribute__((vector_size(32)));
using Double4 = double __attribute__((vector_size(32)));
using Long4 = int64_t __attribute__((vector_size(32)));
using Int4 = int32_t __attribute__((vector_size(16)));

// Whether any lane of a comparison result is true.
template <typename Mask>
inline bool AnyLane(const Mask& mask) {
  constexpr int kLanes = sizeof(Mask) / sizeof(mask[0]);
  bool any = false;
  for (int i = 0; i < kLanes; ++i) any |= mask[i] != 0;
  return any;
}

// How many lanes of a comparison result are true.
inline int CountLanes(const Int8& mask) {
  int count = 0;
  for (int i = 0; i < 8; ++i) count += mask[i] != 0 ? 1 : 0;
  return count;
}

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_TSDF_INTERNAL_LANES_H_
