# Voxel-hashed TSDF with colour: integrate, de-integrate, ray cast; marching
# cubes. Takes plain images + intrinsics + poses (no frames dependency).
bundle_add_library(NAME tsdf
  SOURCES marching_cubes.cc raycast.cc tsdf_volume.cc internal/band_cells.cc
    internal/voxel_update.cc
  PUBLIC_DEPS Bundle::geometry Bundle::util opencv_core)
# The vectorised band and voxel loops: no fused multiply-adds, so that every
# CPU clone gives the same bits, and no FP-trap semantics, so GCC vectorises
# selects.
# (Its own flags: it skips the library PCH, which was built without them.)
set_source_files_properties(internal/band_cells.cc internal/voxel_update.cc
  PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-trapping-math"
  SKIP_PRECOMPILE_HEADERS ON)
