// The inner loop of TSDF integration (tsdf_volume.h): the update of the 512
// voxels of one block by one frame. Private to libbundle/tsdf.
//
// It does, voxel for voxel and in the same IEEE float operations, what the
// per-voxel description in tsdf_volume.h says (projection to the nearest
// pixel, sdf = d - z, skip below -mu, running weighted averages), so its
// output is the same bits on every CPU and for every thread count. A block
// row (8 voxels) is one SIMD vector (internal/lanes.h): projection, the
// decision and the running averages run on all 8 lanes at once; only the
// pixel and voxel loads and stores go lane by lane. On x86-64 with GCC it
// gets an AVX2 clone besides the baseline SSE2 one, chosen at load time.
// The file is compiled without fused multiply-adds, so both clones round
// alike.
#ifndef LIBBUNDLE_TSDF_INTERNAL_VOXEL_UPDATE_H_
#define LIBBUNDLE_TSDF_INTERNAL_VOXEL_UPDATE_H_

#include <cstdint>

#include "libbundle/geometry/eigen_types.h"
#include "libbundle/tsdf/tsdf_volume.h"

namespace bundle {
namespace internal {

// What one frame's update needs, the same for every block.
struct FrameUpdate {
  // Per pixel, row-major with `cols` columns: the depth (metres) where it is
  // integrated, else 0; and the observation weight w(d).
  const float* depth = nullptr;
  const float* weight = nullptr;
  // CV_8UC3 BGR pixels of the colour image (row stride color_step bytes,
  // the depth's size), or nullptr: colours are then left as they are.
  const uint8_t* color = nullptr;
  int color_step = 0;
  int cols = 0;
  // Pinhole intrinsics (pixels) and the open pixel-centre range: a
  // projection (pu, pv) is inside when -0.5 < pu < max_u, -0.5 < pv < max_v.
  float fx = 0.0f;
  float fy = 0.0f;
  float cx = 0.0f;
  float cy = 0.0f;
  float max_u = 0.0f;
  float max_v = 0.0f;
  // mu(d) = truncation + truncation_per_metre * d (metres).
  float truncation = 0.0f;
  float truncation_per_metre = 0.0f;
  float max_weight = 0.0f;  // integration clamps weights to this
  // Colour looked up through the second camera of UpdateBlock (falling back
  // to the depth pixel outside its image).
  bool separate_color = false;
  bool deintegrate = false;
};

// Camera coordinates of a block's voxel (0, 0, 0) and of one voxel step
// along each world axis: voxel (x, y, z) is at
// (corner + y * step_y + z * step_z) + x * step_x, in that order of float
// operations.
struct BlockInCamera {
  Vector3f corner = Vector3f::Zero();
  Vector3f step_x = Vector3f::Zero();
  Vector3f step_y = Vector3f::Zero();
  Vector3f step_z = Vector3f::Zero();
};

// Integrates (or de-integrates) the frame into the kTsdfVoxelsPerBlock
// voxels of one block, seen through the depth camera `in_cam` and the colour
// camera `in_color` (read only with frame.separate_color). Returns the number
// of voxels updated.
int64_t UpdateBlock(const FrameUpdate& frame, const BlockInCamera& in_cam,
                    const BlockInCamera& in_color, TsdfVoxel* voxels);

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_TSDF_INTERNAL_VOXEL_UPDATE_H_
