// The truncation band of a depth image in block cells (tsdf_volume.h, step
// 1 of integration): every valid pixel's ray segment between depths
// d - mu(d) and d + mu(d) walked through the block grid by a 3-D DDA
// (Amanatides & Woo 1987). Private to libbundle/tsdf.
//
// A row is done in two passes: the segments' end points, cells, steps and
// DDA parameters for a run of pixels (four pixels per SIMD vector,
// internal/lanes.h; an AVX2 clone besides the baseline one, chosen at load
// time, no fused multiply-adds), then the walk of each segment. The end
// points are (t + d * z) * s + o with d the ray's world direction: equal up
// to rounding to (R (ray z) + t) * s + o, so the band can differ from one
// computed that way only where an end point lies within a rounding error of
// a block boundary. Both clones give the same bits.
#ifndef LIBBUNDLE_TSDF_INTERNAL_BAND_CELLS_H_
#define LIBBUNDLE_TSDF_INTERNAL_BAND_CELLS_H_

#include <array>
#include <cstdint>
#include <vector>

#include "libbundle/geometry/eigen_types.h"

namespace bundle {
namespace internal {

// Block coordinates packed into 21 bits each (offset), so that sorting the
// keys sorts the coordinates lexicographically (x, then y, then z).
constexpr int64_t kCellKeyOffset = int64_t{1} << 20;
constexpr int kMaxCellCoord = (1 << 20) - 1;

inline uint64_t PackCell(const Vector3i& index) {
  return (static_cast<uint64_t>(index.x() + kCellKeyOffset) << 42) |
         (static_cast<uint64_t>(index.y() + kCellKeyOffset) << 21) |
         static_cast<uint64_t>(index.z() + kCellKeyOffset);
}

inline Vector3i UnpackCell(uint64_t key) {
  constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
  return Vector3i(
      static_cast<int>(static_cast<int64_t>(key >> 42) - kCellKeyOffset),
      static_cast<int>(static_cast<int64_t>((key >> 21) & kMask) -
                       kCellKeyOffset),
      static_cast<int>(static_cast<int64_t>(key & kMask) - kCellKeyOffset));
}

// Collects cell keys; a small direct-mapped cache drops most repeats
// (neighbouring rays cross the same blocks) before the caller's sort.
class CellCollector {
 public:
  explicit CellCollector(std::vector<uint64_t>* keys) : keys_(keys) {
    cache_.fill(~uint64_t{0});
  }
  // `cell` must be within kMaxCellCoord of the origin in every coordinate.
  void Add(const Vector3i& cell) {
    const uint64_t key = PackCell(cell);
    uint64_t& slot = cache_[(key * 0x9E3779B97F4A7C15ull) >> (64 - kCacheBits)];
    if (slot == key) return;
    slot = key;
    keys_->push_back(key);
  }

 private:
  static constexpr int kCacheBits = 10;
  std::array<uint64_t, size_t{1} << kCacheBits> cache_;
  std::vector<uint64_t>* keys_;
};

// What every row of a frame shares, in block-grid units: a world point p is
// at p * to_block + offset.
struct BandGeometry {
  Matrix3d rotation = Matrix3d::Identity();         // world_from_cam
  Vector3d translation_in_grid = Vector3d::Zero();  // t * to_block + offset
  double to_block = 1.0;
  // mu(d) = truncation + truncation_per_metre * d, metres.
  double truncation = 0.0;
  double truncation_per_metre = 0.0;
};

// Adds the cells of the band segments of one image row: depth[u] (metres,
// 0 = no segment) for u in [0, width), rays (ray_x[u], ray_y, 1) in the
// camera.
void AddRowCells(const float* depth, int width, const double* ray_x,
                 double ray_y, const BandGeometry& geometry,
                 CellCollector* cells);

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_TSDF_INTERNAL_BAND_CELLS_H_
