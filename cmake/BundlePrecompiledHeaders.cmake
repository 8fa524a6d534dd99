# Precompiled headers (BUNDLE_PRECOMPILED_HEADERS, default ON).
#
# The standard, Eigen, Ceres-jet, glog, JSON and OpenCV-core headers that
# nearly every translation unit parses are compiled once per group of targets
# that share the flags a PCH must match (-fPIC vs -fPIE, OpenMP, sanitizers,
# the -D macros those headers read) and reused by every target of the group:
#   library     the bundle_add_library targets (-fPIC)
#   executable  the bundle_add_test targets (-fPIE), the same headers plus gtest
# bundlekit (apps/) has its own PCH, with CLI11. Targets whose flags differ
# (libFuzzer coverage in fuzz builds, see BUNDLE_FUZZED_LIBRARIES; the fuzz
# targets; the small test-helper libraries) build without one.
#
# Only third-party headers go in, never project headers, so the layering of
# DESIGN.md still fails at link time. A PCH force-includes its headers, so a
# missing #include of one of them only shows with
# -DBUNDLE_PRECOMPILED_HEADERS=OFF. GCC ignores a PCH built with other flags;
# CMake's -Winvalid-pch makes that visible in the build log.
option(BUNDLE_PRECOMPILED_HEADERS
       "Precompile the common third-party headers (faster builds)" ON)

set(BUNDLE_PCH_HEADERS
    <algorithm> <array> <cmath> <cstdint> <cstdio> <cstring> <filesystem>
    <fstream> <functional> <iostream> <limits> <map> <memory> <optional>
    <random> <set> <sstream> <string> <utility> <vector>
    <Eigen/Core> <Eigen/Geometry> <ceres/jet.h> <glog/logging.h>
    <nlohmann/json.hpp> <opencv2/core.hpp>)
# Targets that give every PCH user the include folders of these headers
# (clang needs them even when the PCH is used; GCC when it ignores one).
set(BUNDLE_PCH_DEPS Eigen3::Eigen Ceres::ceres glog::glog
    nlohmann_json::nlohmann_json opencv_core OpenMP::OpenMP_CXX)

# bundle_use_precompiled_headers(TARGET GROUP): TARGET reuses the PCH of GROUP
# (library | executable), created on first use.
function(bundle_use_precompiled_headers target group)
  if(NOT BUNDLE_PRECOMPILED_HEADERS)
    return()
  endif()
  set(host bundle_pch_${group})
  if(NOT TARGET ${host})
    set(headers ${BUNDLE_PCH_HEADERS})
    set(deps ${BUNDLE_PCH_DEPS})
    if(group STREQUAL "executable")
      list(APPEND headers <gtest/gtest.h>)
      list(APPEND deps GTest::gtest)
    endif()
    set(source ${PROJECT_BINARY_DIR}/pch/${host}.cc)
    if(NOT EXISTS ${source})
      file(WRITE ${source} "// Host of the precompiled header ${host}.\n")
    endif()
    # An object library: nothing is linked, it only builds the PCH.
    add_library(${host} OBJECT ${source})
    target_link_libraries(${host} PRIVATE ${deps})
    if(group STREQUAL "executable")
      # Executables compile with -fPIE, which a PCH must match.
      set_target_properties(${host} PROPERTIES POSITION_INDEPENDENT_CODE OFF)
      target_compile_options(${host} PRIVATE ${CMAKE_CXX_COMPILE_OPTIONS_PIE})
    endif()
    target_precompile_headers(${host} PRIVATE ${headers})
  endif()
  target_precompile_headers(${target} REUSE_FROM ${host})
  _bundle_pch_include_dirs(${target} ${BUNDLE_PCH_DEPS})
endfunction()

# bundle_own_precompiled_headers(TARGET [EXTRA header...]): TARGET (one with
# many sources and flags of its own, e.g. bundlekit) builds its own PCH of the
# common headers plus EXTRA.
function(bundle_own_precompiled_headers target)
  if(NOT BUNDLE_PRECOMPILED_HEADERS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "EXTRA" ${ARGN})
  target_precompile_headers(${target} PRIVATE ${BUNDLE_PCH_HEADERS} ${ARG_EXTRA})
  _bundle_pch_include_dirs(${target} ${BUNDLE_PCH_DEPS})
endfunction()

function(_bundle_pch_include_dirs target)
  foreach(dep IN LISTS ARGN)
    target_include_directories(${target} SYSTEM PRIVATE
        $<TARGET_PROPERTY:${dep},INTERFACE_INCLUDE_DIRECTORIES>)
  endforeach()
endfunction()
