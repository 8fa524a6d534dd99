bundle_add_test(SOURCE expression_test.cc DEPS Bundle::nist)
bundle_add_test(SOURCE nist_test.cc DEPS Bundle::nist TIMEOUT 300)
target_compile_definitions(test_solvers_nist_nist_test
  PRIVATE BUNDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
