bundle_add_library(NAME frames
  SOURCES depth_filter.cc depth_timing.cc frame.cc
  PUBLIC_DEPS Bundle::geometry Bundle::io opencv_core
  PRIVATE_DEPS opencv_imgproc)
# The vectorised depth loops: no fused multiply-adds, so that every CPU clone
# gives the same bits, and no FP-trap semantics, so GCC vectorises selects.
# (Its own flags: it skips the library PCH, which was built without them.)
set_source_files_properties(depth_filter.cc PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-trapping-math"
  SKIP_PRECOMPILE_HEADERS ON)
