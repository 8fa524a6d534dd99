# libFuzzer targets (BUNDLE_BUILD_FUZZERS=ON; clang). Each <name>_fuzzer.cc
# defines LLVMFuzzerTestOneInput; its seed corpus is corpus/<name>/.
# The CTest fuzz/<name>_fuzzer runs every seed once (a regression check of
# the inputs that once crashed, kept in the corpus); scripts/fuzz.sh runs a
# time-boxed search.
function(bundle_add_fuzzer NAME)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  set(target ${NAME}_fuzzer)
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE ${ARG_DEPS})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  add_test(NAME fuzz/${target}
           COMMAND ${target} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${NAME})
  set_tests_properties(fuzz/${target} PROPERTIES TIMEOUT 120 LABELS fuzz)
endfunction()

bundle_add_fuzzer(tum_list DEPS Bundle::io)
bundle_add_fuzzer(trajectory DEPS Bundle::io)
bundle_add_fuzzer(ply DEPS Bundle::io)
bundle_add_fuzzer(sens DEPS Bundle::io opencv_core)
bundle_add_fuzzer(config DEPS Bundle::io)
bundle_add_fuzzer(chunk_shard DEPS Bundle::bundling)
