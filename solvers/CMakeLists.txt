bundle_add_library(NAME solvers
  SOURCES robust_loss.cc nlls_problem.cc block_sparse_matrix.cc
          nlls_evaluator.cc pcg.cc sparse_cholesky.cc solver_options.cc
          solver_summary.cc gauss_newton.cc lbfgs.cc line_search.cc lifting.cc
          ceres_solver.cc solver.cc
  PUBLIC_DEPS Bundle::util Ceres::ceres Eigen3::Eigen
  PRIVATE_DEPS ${CHOLMOD_LIBRARY})
target_include_directories(bundle_solvers PRIVATE ${CHOLMOD_INCLUDE_DIR})
