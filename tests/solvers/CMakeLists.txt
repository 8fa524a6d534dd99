add_library(bundle_solvers_testing STATIC synthetic_scene.cc)
target_link_libraries(bundle_solvers_testing PUBLIC bundle_testing Bundle::geometry Bundle::solvers)
bundle_add_test(SOURCE nist_test.cc DEPS Bundle::solvers TIMEOUT 300)
bundle_add_test(SOURCE solver_test.cc DEPS Bundle::solvers bundle_solvers_testing
  TIMEOUT 300)
bundle_add_test(SOURCE bundle_problem_test.cc
  DEPS Bundle::solvers bundle_solvers_testing)
bundle_add_test(SOURCE bundle_reference_test.cc
  DEPS Bundle::solvers bundle_solvers_testing)
bundle_add_test(SOURCE pcg_test.cc DEPS Bundle::solvers)
bundle_add_benchmark(SOURCE solver_benchmark.cc
  DEPS Bundle::solvers bundle_solvers_testing)
target_compile_definitions(test_solvers_nist_test
  PRIVATE BUNDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
