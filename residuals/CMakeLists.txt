bundle_add_library(NAME residuals
  SOURCES sparse_keypoint_residual.cc noise_aware_keypoint_residual.cc
          point_to_plane_residual.cc
          photometric_residual.cc
  PUBLIC_DEPS Bundle::geometry Ceres::ceres)
