# Sequence readers/writers, trajectory formats, PLY, images, YAML config.
#
# configs/**/*.yaml are compiled into the library (embedded_configs.h), so
# presets and defaults work from any folder. A new or removed file re-runs
# the configure step (CONFIGURE_DEPENDS); an edited one re-runs the embed.
file(GLOB_RECURSE BUNDLE_CONFIG_FILES CONFIGURE_DEPENDS
     RELATIVE ${PROJECT_SOURCE_DIR}/configs ${PROJECT_SOURCE_DIR}/configs/*.yaml)
list(SORT BUNDLE_CONFIG_FILES)
set(config_list ${CMAKE_CURRENT_BINARY_DIR}/embedded_configs.list)
string(REPLACE ";" "\n" config_list_text "${BUNDLE_CONFIG_FILES}")
file(CONFIGURE OUTPUT ${config_list} CONTENT "${config_list_text}\n" @ONLY)
set(config_deps "")
foreach(rel IN LISTS BUNDLE_CONFIG_FILES)
  list(APPEND config_deps ${PROJECT_SOURCE_DIR}/configs/${rel})
endforeach()
set(embedded_cc ${CMAKE_CURRENT_BINARY_DIR}/embedded_configs.cc)
add_custom_command(
  OUTPUT ${embedded_cc}
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/configs
          -DLIST_FILE=${config_list} -DOUTPUT=${embedded_cc}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_configs.cmake
  DEPENDS ${config_list} ${config_deps}
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_configs.cmake
  COMMENT "Embedding configs/*.yaml"
  VERBATIM)

bundle_add_library(NAME io
  SOURCES camera_presets.cc config.cc config_fields.cc
    embedded_configs_lookup.cc folder_sequences.cc image_io.cc invalid_frame.cc ply.cc
    sens_io.cc sequence.cc trajectory_io.cc tum_sequence.cc ${embedded_cc}
  PUBLIC_DEPS Bundle::geometry opencv_core
  PRIVATE_DEPS opencv_imgcodecs opencv_imgproc yaml-cpp nlohmann_json::nlohmann_json ZLIB::ZLIB)

# The file format of the bundling problem (bundle_problem_io.h): its own
# target, so Bundle::io (below frames) does not link the solver stack.
bundle_add_library(NAME problem_io
  SOURCES bundle_problem_io.cc
  PUBLIC_DEPS Bundle::bundle_problem Bundle::util)
