# The controllers of the jobs (DESIGN.md "The three jobs"): short drivers
# over the library's stages returning plain results with their JSON
# (reconstruction_controller.h: bundle, fuse, mesh, evaluate).
bundle_add_library(NAME controllers
  SOURCES report_json.cc reconstruction_controller.cc
  PUBLIC_DEPS Bundle::bundling Bundle::eval Bundle::tsdf Bundle::io
    nlohmann_json::nlohmann_json
  PRIVATE_DEPS Bundle::util)
