# Hierarchical bundling as stages (frame, chunk, global, propagation,
# refinement; bundler.h is the driver over them), shard files of chunk
# results, and TSDF fusion of the result.
bundle_add_library(NAME bundling
  SOURCES bundling_options.cc bundling_summary.cc level_solve.cc
    internal/frame_links.cc frame_stage.cc keyframe_merge.cc chunk_stage.cc
    depth_offset.cc global_stage.cc propagation.cc refinement_stage.cc chunk_shard.cc
    bundler.cc
    reconstruction.cc
  PUBLIC_DEPS Bundle::correspondences Bundle::bundle_problem Bundle::solvers
    Bundle::tsdf Bundle::io Bundle::registration
  PRIVATE_DEPS Bundle::util)
