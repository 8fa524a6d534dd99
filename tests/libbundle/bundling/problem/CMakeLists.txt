bundle_add_test(SOURCE bundle_problem_test.cc
  DEPS Bundle::bundle_problem bundle_testing_problem)
bundle_add_test(SOURCE bundle_reference_test.cc
  DEPS Bundle::bundle_problem bundle_testing_problem)
