# Hierarchical bundling: chunks, local and global solves, keyframes, pose
# propagation, all-frame refinement, and TSDF fusion of the result.
bundle_add_library(NAME bundling
  SOURCES bundling_options.cc bundler.cc reconstruction.cc
  PUBLIC_DEPS Bundle::correspondences Bundle::solvers Bundle::tsdf Bundle::io
    Bundle::tracking
  PRIVATE_DEPS Bundle::util)
