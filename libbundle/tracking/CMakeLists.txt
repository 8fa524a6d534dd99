# Dense camera tracking (KinectFusion-style): frame-to-frame and
# frame-to-model, over the ICP of libbundle/registration.
bundle_add_library(NAME tracking
  SOURCES tracker.cc
  PUBLIC_DEPS Bundle::registration Bundle::frames Bundle::tsdf Bundle::geometry
    Bundle::util opencv_core
  PRIVATE_DEPS opencv_imgproc)
