cmake_minimum_required(VERSION 3.18)
project(bundlekit VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------
# Options
option(BUNDLE_BUILD_TESTS "Build the unit and regression tests" ON)
option(BUNDLE_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
set(BUNDLE_SANITIZE "" CACHE STRING
    "Comma-separated sanitizers for every target, e.g. address,undefined")
option(BUNDLE_BUILD_FUZZERS
       "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(BUNDLE_SANITIZE)
  add_compile_options(-fsanitize=${BUNDLE_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${BUNDLE_SANITIZE})
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # No UBSan checks inside Eigen/Ceres/OpenCV headers (the reason is in the
    # file): sanitized tests about 3.7x faster.
    add_compile_options(
        -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/cmake/ubsan_ignorelist.txt)
  endif()
endif()
if(BUNDLE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "BUNDLE_BUILD_FUZZERS needs clang's libFuzzer: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
endif()
# The libraries the fuzz targets exercise (tests/fuzz links Bundle::io): only
# these get libFuzzer's coverage instrumentation (-fsanitize=fuzzer-no-link) in
# a fuzz build. On the rest it bought nothing and made the sanitized unit tests
# about 2.5x slower (synthetic rendering: 16 s with it, 6.7 s without).
set(BUNDLE_FUZZED_LIBRARIES util geometry io)

# ---------------------------------------------------------------------------
# Dependencies (Debian 12 packages; scripts/deps-debian.txt)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.0 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(flann REQUIRED CONFIG)
find_package(OpenMP REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
include(${PROJECT_SOURCE_DIR}/cmake/BundlePrecompiledHeaders.cmake)

include(GNUInstallDirs)
set(BUNDLE_EXPORT_SET bundlekitTargets)

# bundle_add_library(NAME name SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One target per row of DESIGN.md's layout table; alias Bundle::<name>.
function(bundle_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target bundle_${ARG_NAME})
  add_library(${target} ${ARG_SOURCES})
  add_library(Bundle::${ARG_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME})
  target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/bundlekit>)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  if(BUNDLE_BUILD_FUZZERS AND ARG_NAME IN_LIST BUNDLE_FUZZED_LIBRARIES)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  else()
    bundle_use_precompiled_headers(${target} library)
  endif()
  install(TARGETS ${target} EXPORT ${BUNDLE_EXPORT_SET}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/bundlekit/${rel}
          FILES_MATCHING PATTERN "*.h"
          PATTERN "internal" EXCLUDE PATTERN "*_impl.h" EXCLUDE)
endfunction()

# The layout table's rows, lowest layer first. A folder joins the build once it
# has a CMakeLists.txt.
set(BUNDLE_MODULES
    libbundle/util libbundle/geometry libbundle/io libbundle/eval
    libbundle/synth libbundle/frames libbundle/features
    libbundle/correspondences libbundle/registration libbundle/tracking
    residuals solvers
    solvers/nist libbundle/bundling/problem libbundle/tsdf libbundle/bundling
    libbundle/controllers apps)
foreach(module IN LISTS BUNDLE_MODULES)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(BUNDLE_BUILD_TESTS OR BUNDLE_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---------------------------------------------------------------------------
# Install: headers, configs, and a package config for find_package(bundlekit).
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/bundlekit/configs)
install(EXPORT ${BUNDLE_EXPORT_SET} NAMESPACE Bundle::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bundlekit)
include(CMakePackageConfigHelpers)
file(WRITE ${PROJECT_BINARY_DIR}/bundlekitConfig.cmake.in [=[
@PACKAGE_INIT@
include(CMakeFindDependencyMacro)
find_dependency(Eigen3 NO_MODULE)
find_dependency(Ceres)
find_dependency(OpenCV COMPONENTS core imgproc imgcodecs features2d calib3d)
find_dependency(flann CONFIG)
find_dependency(OpenMP)
find_dependency(yaml-cpp)
find_dependency(nlohmann_json)
find_dependency(ZLIB)
include("${CMAKE_CURRENT_LIST_DIR}/bundlekitTargets.cmake")
check_required_components(bundlekit)
]=])
configure_package_config_file(${PROJECT_BINARY_DIR}/bundlekitConfig.cmake.in
    ${PROJECT_BINARY_DIR}/bundlekitConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bundlekit)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/bundlekitConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/bundlekitConfig.cmake
              ${PROJECT_BINARY_DIR}/bundlekitConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/bundlekit)
