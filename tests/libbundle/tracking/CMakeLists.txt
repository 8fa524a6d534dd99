if(TARGET bundle_testing_synth)
  bundle_add_test(SOURCE tracker_test.cc
    DEPS Bundle::tracking bundle_testing_synth TIMEOUT 300)
endif()
bundle_add_benchmark(SOURCE tracker_benchmark.cc DEPS Bundle::tracking)
if(TARGET bundlekit AND TARGET bundle_testing_synth)
  bundle_add_test(SOURCE textureless_test.cc
    DEPS Bundle::features Bundle::synth Bundle::eval Bundle::io
    bundle_testing_synth nlohmann_json::nlohmann_json TIMEOUT 600
    ARGS $<TARGET_FILE:bundlekit> LABELS regression)
  add_dependencies(test_tracking_textureless_test bundlekit)
endif()
