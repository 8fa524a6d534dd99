# The bundlekit binary: one apps/<name>_command.cc per subcommand
# (basic_commands.cc: the small ones).
add_executable(bundlekit bundlekit.cc front_end_config.cc interruptible_reader.cc
  pipeline_config.cc reconstruct_report.cc sequence_options.cc shards.cc
  solver_config.cc third_party_log.cc tracking_config.cc
  basic_commands.cc compare_command.cc config_command.cc eval_command.cc
  info_command.cc match_command.cc nist_command.cc reconstruct_command.cc
  solve_command.cc synth_command.cc track_command.cc)
target_include_directories(bundlekit PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bundlekit PRIVATE BUNDLE_VERSION="${PROJECT_VERSION}")
target_compile_options(bundlekit PRIVATE -Wall -Wextra -Wno-unused-parameter)
bundle_own_precompiled_headers(bundlekit EXTRA <CLI/CLI.hpp>)
target_link_libraries(bundlekit PRIVATE CLI11::CLI11 Ceres::ceres
  Bundle::controllers Bundle::bundling
  Bundle::util Bundle::geometry Bundle::synth Bundle::io Bundle::solvers
  Bundle::bundle_problem Bundle::problem_io Bundle::nist
  Bundle::eval Bundle::correspondences Bundle::tracking Bundle::frames
  opencv_imgproc opencv_imgcodecs
  nlohmann_json::nlohmann_json)
set_target_properties(bundlekit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS bundlekit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
