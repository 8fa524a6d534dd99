# The linear solvers of solvers/internal/ (headers not installed; tests in
# bundle::internal as the code).
bundle_add_test(SOURCE pcg_test.cc DEPS Bundle::solvers)
