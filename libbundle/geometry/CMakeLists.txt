bundle_add_library(NAME geometry
  SOURCES alignment.cc camera.cc epipolar.cc
  PUBLIC_DEPS Bundle::util Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_calib3d)
