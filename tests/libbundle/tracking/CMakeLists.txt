if(TARGET bundle_testing_synth)
  bundle_add_test(SOURCE tracker_test.cc
    DEPS Bundle::tracking bundle_testing_synth TIMEOUT 300)
endif()
if(TARGET bundlekit)
  bundle_add_test(SOURCE track_command_test.cc
    DEPS Bundle::io nlohmann_json::nlohmann_json TIMEOUT 600 LABELS regression)
  target_compile_definitions(test_tracking_track_command_test PRIVATE
    BUNDLEKIT_BINARY="$<TARGET_FILE:bundlekit>")
  add_dependencies(test_tracking_track_command_test bundlekit)
endif()
bundle_add_benchmark(SOURCE tracker_benchmark.cc DEPS Bundle::tracking)
if(TARGET bundlekit AND TARGET bundle_testing_synth)
  bundle_add_test(SOURCE textureless_test.cc
    DEPS Bundle::features Bundle::synth Bundle::eval Bundle::io
    bundle_testing_synth nlohmann_json::nlohmann_json TIMEOUT 600
    LABELS regression)
  target_compile_definitions(test_tracking_textureless_test PRIVATE
    BUNDLEKIT_BINARY="$<TARGET_FILE:bundlekit>")
  add_dependencies(test_tracking_textureless_test bundlekit)
endif()
if(TARGET bundlekit AND TARGET bundle_testing_synth)
  bundle_add_test(SOURCE track_cli_test.cc
    DEPS Bundle::synth Bundle::io bundle_testing_synth
    nlohmann_json::nlohmann_json TIMEOUT 300)
  target_compile_definitions(test_tracking_track_cli_test PRIVATE
    BUNDLEKIT_BINARY="$<TARGET_FILE:bundlekit>")
  add_dependencies(test_tracking_track_cli_test bundlekit)
endif()
