#include "libbundle/tsdf/internal/band_cells.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "libbundle/tsdf/internal/lanes.h"

namespace bundle {
namespace internal {
namespace {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define BUNDLE_BAND_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define BUNDLE_BAND_CLONES
#endif

constexpr int kRun = 64;  // pixels per setup pass (a multiple of 4)
constexpr double kLimit = 1073741824.0;  // 2^30

// floor(x) as an int, for |x| < 2^30 (beyond, the result is clamped there:
// such cells lie past kMaxCellCoord and are dropped), four at a time.
// std::floor is a libm call on the baseline x86-64 ISA (no SSE4.1
// rounding); this is the same value, and vectorises.
inline Int4 FloorToInt(Double4 x) {
  x = x < -kLimit ? -kLimit - Double4{} : x;        // std::max(x, -kLimit)
  x = kLimit < x ? kLimit - Double4{} : x;          // std::min(x, kLimit)
  const Int4 i = __builtin_convertvector(x, Int4);  // towards zero
  const Long4 above = x < __builtin_convertvector(i, Double4);
  return i + __builtin_convertvector(above, Int4);  // i - 1 there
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

// The set-up of one axis for pixels k..k+3: ray direction `dir` (grid units
// per metre of depth), segment depths z_near .. z_far.
inline void SetUpAxis(double origin, const Double4& dir, const Double4& z_near,
                      const Double4& z_far, int k, Axis* axis) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Double4 inf = kInf - Double4{};
  const Double4 a = origin + dir * z_near;
  const Double4 b = origin + dir * z_far;
  const Int4 cell = FloorToInt(a);
  const Double4 delta = b - a;
  const Int4 up = __builtin_convertvector(delta > 0.0, Int4);
  const Int4 down = __builtin_convertvector(delta < 0.0, Int4);
  const Long4 moves = delta != 0.0;
  const Double4 to_boundary =
      __builtin_convertvector(up ? cell + 1 : cell, Double4) - a;
  const Double4 inverse = 1.0 / delta;
  const Int4 end = FloorToInt(b);
  const Int4 step = up ? 1 - Int4{} : (down ? -1 - Int4{} : Int4{});
  const Double4 t_max = moves ? to_boundary / delta : inf;
  const Double4 t_delta = moves ? (inverse < 0.0 ? -inverse : inverse) : inf;
  for (int i = 0; i < 4; ++i) {
    axis->cell[k + i] = cell[i];
    axis->end[k + i] = end[i];
    axis->step[k + i] = step[i];
    axis->t_max[k + i] = t_max[i];
    axis->t_delta[k + i] = t_delta[i];
  }
}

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
  alignas(32) double rays[kRun];
  for (int u0 = 0; u0 < width; u0 += kRun) {
    const int n = std::min(kRun, width - u0);
    int num_valid = 0;
    for (int k = 0; k < kRun; ++k) {
      // Lanes past the row end get a zero-length segment (never walked).
      const double d = k < n ? depth[u0 + k] : 0.0;
      const double mu = geometry.truncation + geometry.truncation_per_metre * d;
      z_near[k] = std::max(d - mu, 0.0);
      z_far[k] = d + mu;
      rays[k] = k < n ? ray_x[u0 + k] : 0.0;
      num_valid += d > 0.0 ? 1 : 0;
    }
    if (num_valid == 0) continue;
    const int lanes = (n + 3) & ~3;
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < lanes; k += 4) {
        Double4 ray;
        Double4 near;
        Double4 far;
        std::memcpy(&ray, rays + k, sizeof(ray));
        std::memcpy(&near, z_near + k, sizeof(near));
        std::memcpy(&far, z_far + k, sizeof(far));
        // Direction in grid units per metre of depth.
        const Double4 dir = (base[c] + col0[c] * ray) * s;
        SetUpAxis(origin[c], dir, near, far, k, &axes[c]);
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
