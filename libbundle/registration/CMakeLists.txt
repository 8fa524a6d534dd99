# Dense rigid alignment (the ICP family): options, pyramids, sampling,
# association and rejection, one objective per metric, the aligner. Shared by
# the tracker (libbundle/tracking) and the bundler (libbundle/bundling).
bundle_add_library(NAME registration
  SOURCES icp_options.cc icp_summary.cc icp_frame.cc sampling.cc
    association.cc icp.cc
    internal/level_points.cc internal/normal_equations.cc
    internal/icp_objective.cc internal/point_to_point.cc
    internal/point_to_plane.cc internal/point_to_plane_lm.cc
    internal/symmetric.cc internal/level_aligner.cc
  PUBLIC_DEPS Bundle::geometry Bundle::util opencv_core
  PRIVATE_DEPS Bundle::frames flann::flann_cpp opencv_imgproc)
