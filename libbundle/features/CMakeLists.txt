bundle_add_library(NAME features
  SOURCES feature_extractor.cc feature_matcher.cc internal/descriptor_dots.cc
  PUBLIC_DEPS Bundle::frames opencv_core
  PRIVATE_DEPS opencv_features2d opencv_imgproc flann::flann_cpp)
