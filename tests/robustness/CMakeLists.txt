# Robustness battery: each test runs the real bundlekit binary (argv[1]) on
# broken, degenerate or interrupted input (tests/robustness/robustness.h).
add_library(bundle_testing_robustness STATIC robustness.cc)
target_link_libraries(bundle_testing_robustness PUBLIC bundle_testing
  Bundle::io GTest::gtest)
foreach(name bad_input_test degenerate_input_test interrupt_test
    determinism_test hostile_input_test disk_faults_test)
  bundle_add_test(SOURCE ${name}.cc
    DEPS bundle_testing_robustness Bundle::io opencv_imgcodecs
         nlohmann_json::nlohmann_json
    ARGS $<TARGET_FILE:bundlekit> TIMEOUT 300)
  add_dependencies(test_robustness_${name} bundlekit)
endforeach()
# The TSDF's limits called directly (no binary).
bundle_add_test(SOURCE tsdf_limits_test.cc DEPS Bundle::tsdf opencv_core)
