# The controllers of the commands (DESIGN.md "The three jobs" and the tools
# beside them): short drivers over the library's stages returning plain
# results with their JSON. reconstruction_controller.h: bundle, fuse, mesh,
# evaluate; comparison_controller.h (+ comparison_report.h): one problem,
# every solver config; tracking_controller.h: dense ICP tracking;
# pair_matching_controller.h: the front end on frame pairs;
# evaluation_controller.h: ATE/RPE and mesh accuracy.
bundle_add_library(NAME controllers
  SOURCES report_json.cc reconstruction_controller.cc comparison_controller.cc
    comparison_report.cc tracking_controller.cc pair_matching_controller.cc
    evaluation_controller.cc
  PUBLIC_DEPS Bundle::bundling Bundle::eval Bundle::tsdf Bundle::io
    Bundle::tracking Bundle::correspondences Bundle::solvers
    nlohmann_json::nlohmann_json
  PRIVATE_DEPS Bundle::util Bundle::problem_io opencv_imgcodecs opencv_imgproc)
