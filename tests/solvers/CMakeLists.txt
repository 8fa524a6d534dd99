bundle_add_test(SOURCE solver_test.cc DEPS Bundle::solvers bundle_testing_problem
  TIMEOUT 300)
bundle_add_test(SOURCE nlls_problem_test.cc DEPS Bundle::solvers)
bundle_add_test(SOURCE robust_loss_test.cc DEPS Bundle::solvers)
bundle_add_test(SOURCE block_sparse_matrix_test.cc DEPS Bundle::solvers)
bundle_add_benchmark(SOURCE solver_benchmark.cc
  DEPS Bundle::solvers bundle_testing_problem)
add_subdirectory(internal)
