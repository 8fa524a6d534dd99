find_package(GTest REQUIRED)
include(GoogleTest)

# bundle_add_test(SOURCE foo_test.cc DEPS Bundle::x ... [LABELS ...])
# CTest name: <folder>/<stem>, the folder relative to tests/ without a
# leading libbundle/, e.g. tests/libbundle/tsdf/tsdf_volume_test.cc
# -> tsdf/tsdf_volume_test and tests/solvers/nist/nist_test.cc
# -> solvers/nist/nist_test, so `ctest -R tsdf/` selects a module and
# `ctest -R solvers/` its sub-targets too. Target test_<folder>_<stem> with
# '/' as '_', binary build/tests/<folder>/<stem>.
function(bundle_add_test)
  cmake_parse_arguments(ARG "" "SOURCE;TIMEOUT" "DEPS;LABELS;ARGS" ${ARGN})
  get_filename_component(stem ${ARG_SOURCE} NAME_WE)
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR}/tests
       ${CMAKE_CURRENT_SOURCE_DIR})
  string(REGEX REPLACE "^libbundle/" "" folder "${folder}")
  string(REPLACE "/" "_" target_folder "${folder}")
  set(target test_${target_folder}_${stem})
  set(exclude "")
  if(BUNDLE_SANITIZE AND regression IN_LIST ARG_LABELS)
    # Regression tests measure the accuracy of the optimised build; the
    # sanitized one (scripts/sanitizers.sh) runs the unit tests alone.
    set(exclude EXCLUDE_FROM_ALL)
  endif()
  add_executable(${target} ${exclude} ${ARG_SOURCE})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} bundle_testing GTest::gtest_main)
  bundle_use_precompiled_headers(${target} executable)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${stem}
      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/${folder})
  add_test(NAME ${folder}/${stem} COMMAND ${target} ${ARG_ARGS})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  if(BUNDLE_SANITIZE)
    # Sanitized code runs a few times slower.
    math(EXPR ARG_TIMEOUT "${ARG_TIMEOUT} * 4")
  endif()
  set_tests_properties(${folder}/${stem} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
      ENVIRONMENT "BUNDLE_SHARED_DATA=${PROJECT_SOURCE_DIR}/../shared/data;OMP_NUM_THREADS=2")
  if(ARG_LABELS)
    set_tests_properties(${folder}/${stem} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
  if(regression IN_LIST ARG_LABELS)
    set_property(GLOBAL APPEND PROPERTY BUNDLE_REGRESSION_TARGETS ${target})
  endif()
endfunction()

# bundle_add_benchmark(SOURCE foo_benchmark.cc DEPS ...): not a test.
function(bundle_add_benchmark)
  cmake_parse_arguments(ARG "" "SOURCE" "DEPS" ${ARGN})
  if(NOT BUNDLE_BUILD_BENCHMARKS)
    return()
  endif()
  find_package(benchmark REQUIRED)
  get_filename_component(stem ${ARG_SOURCE} NAME_WE)
  add_executable(${stem} ${ARG_SOURCE})
  target_link_libraries(${stem} PRIVATE ${ARG_DEPS} bundle_testing benchmark::benchmark_main)
  set_target_properties(${stem} PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks)
endfunction()

add_subdirectory(testing)
foreach(module IN LISTS BUNDLE_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/CMakeLists.txt)
  add_subdirectory(cmake)
endif()
foreach(extra regression robustness)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${extra}/CMakeLists.txt)
    add_subdirectory(${extra})
  endif()
endforeach()
if(BUNDLE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# What `ctest -L regression` runs, and nothing else: the GCC stage of
# scripts/test.sh builds this (the unit tests run in the sanitized stage).
get_property(regression_targets GLOBAL PROPERTY BUNDLE_REGRESSION_TARGETS)
add_custom_target(bundle_regression_tests)
if(regression_targets)
  add_dependencies(bundle_regression_tests bundlekit ${regression_targets})
endif()
