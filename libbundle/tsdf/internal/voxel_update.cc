#include "libbundle/tsdf/internal/voxel_update.h"

#include <algorithm>

namespace bundle {
namespace internal {
namespace {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define BUNDLE_VOXEL_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define BUNDLE_VOXEL_CLONES
#endif

constexpr int kRow = kTsdfBlockSize;  // voxels along x, one pass each

}  // namespace

BUNDLE_VOXEL_CLONES
int64_t UpdateBlock(const FrameUpdate& frame, const BlockInCamera& in_cam,
                    const BlockInCamera& in_color, TsdfVoxel* voxels) {
  const bool use_color = frame.color != nullptr;
  const bool separate_color = use_color && frame.separate_color;
  int64_t count = 0;
  // One block row, structure of arrays.
  alignas(32) float z_cam[kRow];
  alignas(32) int32_t pixel[kRow];         // depth pixel index, -1 = outside
  alignas(32) int32_t color_offset[kRow];  // byte offset of the colour pixel
  alignas(32) float d[kRow];
  alignas(32) float w[kRow];
  alignas(32) int32_t update[kRow];
  alignas(32) float tsdf[kRow];
  alignas(32) float rgb[3][kRow];
  alignas(32) float old_sdf[kRow];
  alignas(32) float old_weight[kRow];
  alignas(32) float old_rgb[3][kRow];
  for (int z = 0; z < kTsdfBlockSize; ++z) {
    for (int y = 0; y < kTsdfBlockSize; ++y) {
      const Vector3f row_in_cam = in_cam.corner +
                                  static_cast<float>(y) * in_cam.step_y +
                                  static_cast<float>(z) * in_cam.step_z;
      // Project: pixel of every voxel of the row (vectorised).
      int32_t any_inside = 0;
      for (int x = 0; x < kRow; ++x) {
        const float fx_index = static_cast<float>(x);
        const float px = row_in_cam.x() + fx_index * in_cam.step_x.x();
        const float py = row_in_cam.y() + fx_index * in_cam.step_x.y();
        const float pz = row_in_cam.z() + fx_index * in_cam.step_x.z();
        const float inv_z = 1.0f / pz;
        const float pu = frame.fx * px * inv_z + frame.cx;
        const float pv = frame.fy * py * inv_z + frame.cy;
        const bool inside = (pz > 0.0f) & (pu > -0.5f) & (pv > -0.5f) &
                            (pu < frame.max_u) & (pv < frame.max_v);
        const int32_t u = static_cast<int32_t>((inside ? pu : 0.0f) + 0.5f);
        const int32_t v = static_cast<int32_t>((inside ? pv : 0.0f) + 0.5f);
        z_cam[x] = pz;
        pixel[x] = inside ? v * frame.cols + u : -1;
        color_offset[x] = v * frame.color_step + 3 * u;
        any_inside |= inside ? 1 : 0;
      }
      if (any_inside == 0) continue;
      // Gather the pixels' depth and weight.
      for (int x = 0; x < kRow; ++x) {
        const int32_t p = pixel[x] >= 0 ? pixel[x] : 0;
        d[x] = frame.depth[p];
        w[x] = frame.weight[p];
      }
      // Decide (vectorised): valid depth, not hidden behind the surface.
      int32_t num_update = 0;
      for (int x = 0; x < kRow; ++x) {
        const float mu = frame.truncation + frame.truncation_per_metre * d[x];
        const float sdf = d[x] - z_cam[x];
        const bool updates = (pixel[x] >= 0) & (d[x] > 0.0f) & !(sdf < -mu);
        update[x] = updates ? 1 : 0;
        tsdf[x] = std::min(sdf, mu);
        num_update += update[x];
      }
      if (num_update == 0) continue;
      count += num_update;
      TsdfVoxel* row_voxels = voxels + TsdfBlock::LinearIndex(0, y, z);
      for (int x = 0; x < kRow; ++x) {
        old_sdf[x] = row_voxels[x].sdf;
        old_weight[x] = row_voxels[x].weight;
        for (int c = 0; c < 3; ++c) old_rgb[c][x] = row_voxels[x].color[c];
      }
      if (use_color) {
        if (separate_color) {
          // The colour pixel of the colour camera, where it sees the voxel.
          const Vector3f color_row = in_color.corner +
                                     static_cast<float>(y) * in_color.step_y +
                                     static_cast<float>(z) * in_color.step_z;
          for (int x = 0; x < kRow; ++x) {
            const float fx_index = static_cast<float>(x);
            const float px = color_row.x() + fx_index * in_color.step_x.x();
            const float py = color_row.y() + fx_index * in_color.step_x.y();
            const float pz = color_row.z() + fx_index * in_color.step_x.z();
            const float inv_z = 1.0f / pz;
            const float color_u = frame.fx * px * inv_z + frame.cx;
            const float color_v = frame.fy * py * inv_z + frame.cy;
            const bool inside = (pz > 0.0f) & (color_u > -0.5f) &
                                (color_v > -0.5f) & (color_u < frame.max_u) &
                                (color_v < frame.max_v);
            const int32_t u =
                static_cast<int32_t>((inside ? color_u : 0.0f) + 0.5f);
            const int32_t v =
                static_cast<int32_t>((inside ? color_v : 0.0f) + 0.5f);
            color_offset[x] =
                inside ? v * frame.color_step + 3 * u : color_offset[x];
          }
        }
        for (int x = 0; x < kRow; ++x) {
          if (update[x] == 0) {
            rgb[0][x] = rgb[1][x] = rgb[2][x] = 0.0f;
            continue;
          }
          const uint8_t* bgr = frame.color + color_offset[x];
          rgb[0][x] = bgr[2];
          rgb[1][x] = bgr[1];
          rgb[2][x] = bgr[0];
        }
      } else {
        for (int c = 0; c < 3; ++c) {
          for (int x = 0; x < kRow; ++x) rgb[c][x] = old_rgb[c][x];
        }
      }
      // Update (vectorised): running weighted means; voxels not updated
      // keep their values.
      alignas(32) float new_sdf[kRow];
      alignas(32) float new_weight[kRow];
      alignas(32) float new_rgb[3][kRow];
      if (!frame.deintegrate) {
        for (int x = 0; x < kRow; ++x) {
          const float ow = old_weight[x];
          const float nw = ow + w[x];
          const float sdf = (ow * old_sdf[x] + w[x] * tsdf[x]) / nw;
          const bool updates = update[x] != 0;
          new_sdf[x] = updates ? sdf : old_sdf[x];
          new_weight[x] = updates ? std::min(nw, frame.max_weight) : ow;
          for (int c = 0; c < 3; ++c) {
            const float mean = (ow * old_rgb[c][x] + w[x] * rgb[c][x]) / nw;
            new_rgb[c][x] = updates ? mean : old_rgb[c][x];
          }
        }
      } else {
        for (int x = 0; x < kRow; ++x) {
          const float ow = old_weight[x];
          const float nw = ow - w[x];
          // A weight back to (about) zero resets the voxel to empty.
          const bool empty = nw <= 1e-6f * w[x];
          const float sdf = (ow * old_sdf[x] - w[x] * tsdf[x]) / nw;
          const bool updates = update[x] != 0;
          new_sdf[x] = updates ? (empty ? 0.0f : sdf) : old_sdf[x];
          new_weight[x] = updates ? (empty ? 0.0f : nw) : ow;
          for (int c = 0; c < 3; ++c) {
            const float mean = (ow * old_rgb[c][x] - w[x] * rgb[c][x]) / nw;
            new_rgb[c][x] = updates ? (empty ? 0.0f : mean) : old_rgb[c][x];
          }
        }
      }
      for (int x = 0; x < kRow; ++x) {
        row_voxels[x].sdf = new_sdf[x];
        row_voxels[x].weight = new_weight[x];
        for (int c = 0; c < 3; ++c) row_voxels[x].color[c] = new_rgb[c][x];
      }
    }
  }
  return count;
}

}  // namespace internal
}  // namespace bundle
