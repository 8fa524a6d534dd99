bundle_add_test(SOURCE nist_test.cc DEPS Bundle::solvers TIMEOUT 300)
bundle_add_test(SOURCE solver_test.cc DEPS Bundle::solvers bundle_testing_problem
  TIMEOUT 300)
bundle_add_test(SOURCE pcg_test.cc DEPS Bundle::solvers)
bundle_add_benchmark(SOURCE solver_benchmark.cc
  DEPS Bundle::solvers bundle_testing_problem)
target_compile_definitions(test_solvers_nist_test
  PRIVATE BUNDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
