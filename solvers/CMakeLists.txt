# The generic nonlinear least-squares core (DESIGN.md "Solvers"): the public
# problem, evaluator, block-sparse matrix, robust losses, options, summary
# and the solver factory (solver.h); internal/ holds the minimisers behind
# the factory and the linear solvers (PCG, CHOLMOD, dense LDLT), not
# installed. Knows nothing of poses or bundling.
bundle_add_library(NAME solvers
  SOURCES robust_loss.cc nlls_problem.cc block_sparse_matrix.cc
          nlls_evaluator.cc internal/pcg.cc internal/sparse_cholesky.cc
          solver_options.cc solver_summary.cc internal/gauss_newton.cc
          internal/lbfgs.cc internal/line_search.cc internal/lifting.cc
          internal/ceres_solver.cc solver.cc
  PUBLIC_DEPS Bundle::util Ceres::ceres Eigen3::Eigen
  PRIVATE_DEPS ${CHOLMOD_LIBRARY})
target_include_directories(bundle_solvers PRIVATE ${CHOLMOD_INCLUDE_DIR})
