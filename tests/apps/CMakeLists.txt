# Command-line tests: each runs the bundlekit binary given as its argument.
bundle_add_test(SOURCE eval_command_test.cc
  DEPS Bundle::io Bundle::eval nlohmann_json::nlohmann_json
  ARGS $<TARGET_FILE:bundlekit>)
add_dependencies(test_apps_eval_command_test bundlekit)
bundle_add_test(SOURCE info_command_test.cc DEPS Bundle::io opencv_imgcodecs
  ARGS $<TARGET_FILE:bundlekit>)
add_dependencies(test_apps_info_command_test bundlekit)
bundle_add_test(SOURCE match_command_test.cc
  DEPS Bundle::util nlohmann_json::nlohmann_json
  ARGS $<TARGET_FILE:bundlekit> TIMEOUT 300)
add_dependencies(test_apps_match_command_test bundlekit)
foreach(name solve_command_test compare_command_test)
  bundle_add_test(SOURCE ${name}.cc
    DEPS Bundle::io Bundle::util Bundle::problem_io bundle_testing_problem
         nlohmann_json::nlohmann_json
    ARGS $<TARGET_FILE:bundlekit> TIMEOUT 300)
  add_dependencies(test_apps_${name} bundlekit)
  target_compile_definitions(test_apps_${name}
    PRIVATE BUNDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
bundle_add_test(SOURCE report_browser_test.cc
  DEPS Bundle::io Bundle::util Bundle::problem_io bundle_testing_problem opencv_imgcodecs
  ARGS $<TARGET_FILE:bundlekit> TIMEOUT 300)
add_dependencies(test_apps_report_browser_test bundlekit)
# Config mapping of the front end (compiled in: apps/ has no library).
bundle_add_test(SOURCE front_end_config_test.cc
  DEPS Bundle::bundling Bundle::synth Bundle::io)
target_sources(test_apps_front_end_config_test PRIVATE
  ${PROJECT_SOURCE_DIR}/apps/front_end_config.cc)
# Config mapping of bundlekit track's tracking: section.
bundle_add_test(SOURCE tracking_config_test.cc
  DEPS Bundle::bundling Bundle::tracking Bundle::synth Bundle::io)
target_sources(test_apps_tracking_config_test PRIVATE
  ${PROJECT_SOURCE_DIR}/apps/tracking_config.cc)
# The one field list (apps/option_fields.h): reading, the generated
# configs/default.yaml, --explain.
bundle_add_test(SOURCE option_fields_test.cc
  DEPS Bundle::bundling Bundle::synth Bundle::tracking Bundle::io)
target_sources(test_apps_option_fields_test PRIVATE
  ${PROJECT_SOURCE_DIR}/apps/pipeline_config.cc)
target_compile_definitions(test_apps_option_fields_test
  PRIVATE BUNDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
bundle_add_test(SOURCE reconstruct_shards_test.cc DEPS Bundle::util
  ARGS $<TARGET_FILE:bundlekit> TIMEOUT 300)
add_dependencies(test_apps_reconstruct_shards_test bundlekit)
# bundlekit track: usage and TUM fr1/xyz (regression), and its options and
# report on a synthetic sequence.
bundle_add_test(SOURCE track_command_test.cc
  DEPS Bundle::io nlohmann_json::nlohmann_json
  ARGS $<TARGET_FILE:bundlekit> TIMEOUT 600 LABELS regression)
add_dependencies(test_apps_track_command_test bundlekit)
bundle_add_test(SOURCE track_cli_test.cc
  DEPS Bundle::synth Bundle::io bundle_testing_synth
  nlohmann_json::nlohmann_json ARGS $<TARGET_FILE:bundlekit> TIMEOUT 300)
add_dependencies(test_apps_track_cli_test bundlekit)
