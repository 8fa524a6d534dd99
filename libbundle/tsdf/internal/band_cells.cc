#include "libbundle/tsdf/internal/band_cells.h"

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace bundle {
namespace internal {
namespace {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define BUNDLE_BAND_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define BUNDLE_BAND_CLONES
#endif

constexpr int kRun = 64;  // pixels per setup pass

// floor(x) as an int, for |x| < 2^30 (beyond, the result is clamped there:
// such cells lie past kMaxCellCoord and are dropped). std::floor is a libm
// call on the baseline x86-64 ISA (no SSE4.1 rounding); this is the same
// value, and vectorises.
inline int32_t FloorToInt(double x) {
  constexpr double kLimit = 1073741824.0;  // 2^30
  x = std::min(std::max(x, -kLimit), kLimit);
  const int32_t i = static_cast<int32_t>(x);  // truncation towards zero
  return x < static_cast<double>(i) ? i - 1 : i;
}

// One axis of the DDA set-up: the first boundary crossing (segment
// parameter, 0..1 along a -> b) and the parameter step per cell.
struct Axis {
  int32_t cell[kRun];
  int32_t end[kRun];
  int32_t step[kRun];
  double t_max[kRun];
  double t_delta[kRun];
};

inline bool InRange(int32_t c) { return std::abs(c) <= kMaxCellCoord; }

// The cells the DDA visits from `cell` to `end`.
void Walk(Vector3i cell, const Vector3i& end, const Vector3i& step,
          Vector3d t_max, const Vector3d& t_delta, CellCollector* cells) {
  // Cells of the walk lie in the box spanned by its two end cells.
  const bool in_range = InRange(cell.x()) && InRange(cell.y()) &&
                        InRange(cell.z()) && InRange(end.x()) &&
                        InRange(end.y()) && InRange(end.z());
  // A segment crosses at most |end - cell|_1 cell boundaries.
  const int max_steps = (end - cell).cwiseAbs().sum() + 1;
  for (int i = 0; i < max_steps; ++i) {
    if (in_range || cell.cwiseAbs().maxCoeff() <= kMaxCellCoord) {
      cells->Add(cell);  // else ~80 km away: dropped
    }
    if (cell == end) break;
    int axis = 0;
    if (t_max[1] < t_max[axis]) axis = 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    if (t_max[axis] > 1.0) break;
    cell[axis] += step[axis];
    t_max[axis] += t_delta[axis];
  }
}

}  // namespace

BUNDLE_BAND_CLONES
void AddRowCells(const float* depth, int width, const double* ray_x,
                 double ray_y, const BandGeometry& geometry,
                 CellCollector* cells) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Matrix3d& r = geometry.rotation;
  const double s = geometry.to_block;
  // World direction of the ray (ray_x, ray_y, 1), without its x part.
  const double base[3] = {r(0, 1) * ray_y + r(0, 2), r(1, 1) * ray_y + r(1, 2),
                          r(2, 1) * ray_y + r(2, 2)};
  const double col0[3] = {r(0, 0), r(1, 0), r(2, 0)};
  const double origin[3] = {geometry.translation_in_grid.x(),
                            geometry.translation_in_grid.y(),
                            geometry.translation_in_grid.z()};
  alignas(32) Axis axes[3];
  alignas(32) double z_near[kRun];
  alignas(32) double z_far[kRun];
  for (int u0 = 0; u0 < width; u0 += kRun) {
    const int n = std::min(kRun, width - u0);
    int num_valid = 0;
    for (int k = 0; k < n; ++k) {
      const double d = depth[u0 + k];
      const double mu = geometry.truncation + geometry.truncation_per_metre * d;
      z_near[k] = std::max(d - mu, 0.0);
      z_far[k] = d + mu;
      num_valid += depth[u0 + k] > 0.0f ? 1 : 0;
    }
    if (num_valid == 0) continue;
    for (int c = 0; c < 3; ++c) {
      Axis& axis = axes[c];
      for (int k = 0; k < n; ++k) {
        // Direction in grid units per metre of depth.
        const double dir = (base[c] + col0[c] * ray_x[u0 + k]) * s;
        const double a = origin[c] + dir * z_near[k];
        const double b = origin[c] + dir * z_far[k];
        const int32_t cell = FloorToInt(a);
        const double delta = b - a;
        const double to_boundary =
            static_cast<double>(delta > 0.0 ? cell + 1 : cell) - a;
        axis.cell[k] = cell;
        axis.end[k] = FloorToInt(b);
        axis.step[k] = delta > 0.0 ? 1 : (delta < 0.0 ? -1 : 0);
        axis.t_max[k] = delta != 0.0 ? to_boundary / delta : kInf;
        axis.t_delta[k] = delta != 0.0 ? std::abs(1.0 / delta) : kInf;
      }
    }
    for (int k = 0; k < n; ++k) {
      if (!(depth[u0 + k] > 0.0f)) continue;
      Walk(Vector3i(axes[0].cell[k], axes[1].cell[k], axes[2].cell[k]),
           Vector3i(axes[0].end[k], axes[1].end[k], axes[2].end[k]),
           Vector3i(axes[0].step[k], axes[1].step[k], axes[2].step[k]),
           Vector3d(axes[0].t_max[k], axes[1].t_max[k], axes[2].t_max[k]),
           Vector3d(axes[0].t_delta[k], axes[1].t_delta[k], axes[2].t_delta[k]),
           cells);
    }
  }
}

}  // namespace internal
}  // namespace bundle
