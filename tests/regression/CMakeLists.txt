# Regression tests (label `regression`): the whole pipeline against ground
# truth, bounds in bounds.yaml (read by bounds.h).
add_library(bundle_testing_bounds STATIC bounds.cc)
target_link_libraries(bundle_testing_bounds PUBLIC bundle_testing Bundle::io)
target_compile_definitions(bundle_testing_bounds
  PRIVATE BUNDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
bundle_add_test(SOURCE reconstruct_regression_test.cc
  DEPS bundle_testing_bundling bundle_testing_bounds Bundle::bundling
       Bundle::synth Bundle::eval Bundle::io
  LABELS regression TIMEOUT 900)
target_include_directories(test_regression_reconstruct_regression_test
  PRIVATE ${PROJECT_SOURCE_DIR})
bundle_add_test(SOURCE compare_regression_test.cc
  DEPS bundle_testing_bounds Bundle::io Bundle::util Bundle::problem_io bundle_testing_problem
       nlohmann_json::nlohmann_json
  ARGS $<TARGET_FILE:bundlekit> LABELS regression TIMEOUT 600)
add_dependencies(test_regression_compare_regression_test bundlekit)
target_compile_definitions(test_regression_compare_regression_test
  PRIVATE BUNDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
bundle_add_test(SOURCE compare_tum_regression_test.cc
  DEPS bundle_testing_bounds Bundle::io Bundle::util bundle_testing nlohmann_json::nlohmann_json
  ARGS $<TARGET_FILE:bundlekit> LABELS regression TIMEOUT 900)
add_dependencies(test_regression_compare_tum_regression_test bundlekit)
target_compile_definitions(test_regression_compare_tum_regression_test
  PRIVATE BUNDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
