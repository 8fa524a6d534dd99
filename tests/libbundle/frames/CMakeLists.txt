bundle_add_test(SOURCE frame_test.cc DEPS Bundle::frames opencv_imgproc)
bundle_add_benchmark(SOURCE frame_benchmark.cc
  DEPS Bundle::frames Bundle::features Bundle::io opencv_imgproc)
if(TARGET bundle_testing_synth)
  bundle_add_test(SOURCE depth_timing_test.cc
    DEPS Bundle::frames Bundle::features bundle_testing_synth opencv_core)
endif()
