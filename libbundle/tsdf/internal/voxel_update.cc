#include "libbundle/tsdf/internal/voxel_update.h"

#include "libbundle/tsdf/internal/lanes.h"

namespace bundle {
namespace internal {
namespace {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define BUNDLE_VOXEL_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define BUNDLE_VOXEL_CLONES
#endif
// Helpers are inlined into each clone of UpdateBlock (and so compiled for
// its ISA).
#define BUNDLE_VOXEL_INLINE inline __attribute__((always_inline))

static_assert(kTsdfBlockSize == 8, "a block row is one Float8");

// The 8 voxels of a block row seen through one camera.
struct RowProjection {
  Float8 z;           // camera z, metres
  Int8 inside;        // projects into the open pixel-centre range
  Int8 pixel;         // v * cols + u of the nearest pixel; -1 outside
  Int8 color_offset;  // v * color_step + 3 * u (pixel (0, 0) outside)
};

// Voxel x of the row is at row + x * step_x (camera coordinates).
BUNDLE_VOXEL_INLINE RowProjection ProjectRow(const FrameUpdate& frame,
                                             const Vector3f& row,
                                             const Vector3f& step_x) {
  const Float8 lane = {0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f};
  const Float8 zero = {};
  const Float8 px = row.x() + lane * step_x.x();
  const Float8 py = row.y() + lane * step_x.y();
  const Float8 pz = row.z() + lane * step_x.z();
  const Float8 inv_z = 1.0f / pz;
  const Float8 pu = frame.fx * px * inv_z + frame.cx;
  const Float8 pv = frame.fy * py * inv_z + frame.cy;
  RowProjection out;
  out.z = pz;
  out.inside = (pz > 0.0f) & (pu > -0.5f) & (pv > -0.5f) & (pu < frame.max_u) &
               (pv < frame.max_v);
  const Int8 u = __builtin_convertvector((out.inside ? pu : zero) + 0.5f, Int8);
  const Int8 v = __builtin_convertvector((out.inside ? pv : zero) + 0.5f, Int8);
  const Int8 outside = {-1, -1, -1, -1, -1, -1, -1, -1};
  out.pixel = out.inside ? v * frame.cols + u : outside;
  out.color_offset = v * frame.color_step + 3 * u;
  return out;
}

// The RGB (0..255) of the colour pixels of the lanes that update (0
// elsewhere).
BUNDLE_VOXEL_INLINE void GatherColors(const FrameUpdate& frame,
                                      const Int8& color_offset,
                                      const Int8& update, Float8 rgb[3]) {
  for (int x = 0; x < kTsdfBlockSize; ++x) {
    const uint8_t* bgr = frame.color + color_offset[x];
    const bool updates = update[x] != 0;
    rgb[0][x] = updates ? bgr[2] : 0.0f;
    rgb[1][x] = updates ? bgr[1] : 0.0f;
    rgb[2][x] = updates ? bgr[0] : 0.0f;
  }
}

// The voxels of one row, structure of arrays.
struct RowVoxels {
  Float8 sdf;
  Float8 weight;
  Float8 rgb[3];
};

BUNDLE_VOXEL_INLINE RowVoxels LoadRow(const TsdfVoxel* voxels) {
  RowVoxels row = {};
  for (int x = 0; x < kTsdfBlockSize; ++x) {
    row.sdf[x] = voxels[x].sdf;
    row.weight[x] = voxels[x].weight;
    for (int c = 0; c < 3; ++c) row.rgb[c][x] = voxels[x].color[c];
  }
  return row;
}

BUNDLE_VOXEL_INLINE void StoreRow(const RowVoxels& row, TsdfVoxel* voxels) {
  for (int x = 0; x < kTsdfBlockSize; ++x) {
    voxels[x].sdf = row.sdf[x];
    voxels[x].weight = row.weight[x];
    for (int c = 0; c < 3; ++c) voxels[x].color[c] = row.rgb[c][x];
  }
}

// Running weighted means of sdf and colour; lanes that do not update keep
// their values.
BUNDLE_VOXEL_INLINE RowVoxels Integrated(const RowVoxels& old, const Float8& w,
                                         const Float8& tsdf,
                                         const Float8 rgb[3],
                                         const Int8& update, float max_weight) {
  const Float8 nw = old.weight + w;
  const Float8 cap = max_weight - Float8{};
  RowVoxels out;
  out.sdf = update ? (old.weight * old.sdf + w * tsdf) / nw : old.sdf;
  out.weight = update ? (cap < nw ? cap : nw) : old.weight;
  for (int c = 0; c < 3; ++c) {
    const Float8 mean = (old.weight * old.rgb[c] + w * rgb[c]) / nw;
    out.rgb[c] = update ? mean : old.rgb[c];
  }
  return out;
}

// The inverse of Integrated; a weight back to (about) zero resets the voxel
// to empty.
BUNDLE_VOXEL_INLINE RowVoxels Deintegrated(const RowVoxels& old,
                                           const Float8& w, const Float8& tsdf,
                                           const Float8 rgb[3],
                                           const Int8& update) {
  const Float8 zero = {};
  const Float8 nw = old.weight - w;
  const Int8 empty = nw <= 1e-6f * w;
  const Float8 sdf = (old.weight * old.sdf - w * tsdf) / nw;
  RowVoxels out;
  out.sdf = update ? (empty ? zero : sdf) : old.sdf;
  out.weight = update ? (empty ? zero : nw) : old.weight;
  for (int c = 0; c < 3; ++c) {
    const Float8 mean = (old.weight * old.rgb[c] - w * rgb[c]) / nw;
    out.rgb[c] = update ? (empty ? zero : mean) : old.rgb[c];
  }
  return out;
}

}  // namespace

BUNDLE_VOXEL_CLONES
int64_t UpdateBlock(const FrameUpdate& frame, const BlockInCamera& in_cam,
                    const BlockInCamera& in_color, TsdfVoxel* voxels) {
  const bool use_color = frame.color != nullptr;
  const bool separate_color = use_color && frame.separate_color;
  int64_t count = 0;
  for (int z = 0; z < kTsdfBlockSize; ++z) {
    for (int y = 0; y < kTsdfBlockSize; ++y) {
      const Vector3f row_in_cam = in_cam.corner +
                                  static_cast<float>(y) * in_cam.step_y +
                                  static_cast<float>(z) * in_cam.step_z;
      const RowProjection seen = ProjectRow(frame, row_in_cam, in_cam.step_x);
      if (!AnyLane(seen.inside)) continue;
      // The pixels' depth and weight (pixel 0 for lanes outside).
      Float8 d = {};
      Float8 w = {};
      for (int x = 0; x < kTsdfBlockSize; ++x) {
        const int32_t p = seen.pixel[x] >= 0 ? seen.pixel[x] : 0;
        d[x] = frame.depth[p];
        w[x] = frame.weight[p];
      }
      // Valid depth, not hidden behind the surface.
      const Float8 mu = frame.truncation + frame.truncation_per_metre * d;
      const Float8 sdf = d - seen.z;
      const Int8 update = seen.inside & (d > 0.0f) & ~(sdf < -mu);
      const int num_update = CountLanes(update);
      if (num_update == 0) continue;
      count += num_update;
      const Float8 tsdf = mu < sdf ? mu : sdf;  // std::min(sdf, mu)
      TsdfVoxel* row_voxels = voxels + TsdfBlock::LinearIndex(0, y, z);
      const RowVoxels old = LoadRow(row_voxels);
      Float8 rgb[3] = {};
      if (!use_color) {
        for (int c = 0; c < 3; ++c) rgb[c] = old.rgb[c];
      } else if (!separate_color) {
        GatherColors(frame, seen.color_offset, update, rgb);
      } else {
        // The colour camera's pixel, where it sees the voxel.
        const Vector3f color_row = in_color.corner +
                                   static_cast<float>(y) * in_color.step_y +
                                   static_cast<float>(z) * in_color.step_z;
        const RowProjection colored =
            ProjectRow(frame, color_row, in_color.step_x);
        GatherColors(frame,
                     colored.inside ? colored.color_offset : seen.color_offset,
                     update, rgb);
      }
      StoreRow(frame.deintegrate
                   ? Deintegrated(old, w, tsdf, rgb, update)
                   : Integrated(old, w, tsdf, rgb, update, frame.max_weight),
               row_voxels);
    }
  }
  return count;
}

}  // namespace internal
}  // namespace bundle
