bundle_add_test(SOURCE feature_test.cc DEPS Bundle::features opencv_imgproc)
if(TARGET bundle_testing_synth)
  bundle_add_test(SOURCE distorted_camera_test.cc
    DEPS Bundle::features bundle_testing_synth)
endif()
bundle_add_test(SOURCE internal/descriptor_dots_test.cc
  DEPS Bundle::features opencv_imgproc)
