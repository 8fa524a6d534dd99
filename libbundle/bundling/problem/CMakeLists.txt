# The bundling problem (BundleProblem: poses, sparse and dense terms, their
# weights and losses) as the generic NLLS problem of solvers/, and its
# reference optimum. Below libbundle/bundling, beside the solvers it feeds.
bundle_add_library(NAME bundle_problem
  SOURCES bundle_problem.cc bundle_reference.cc
  PUBLIC_DEPS Bundle::residuals Bundle::solvers Bundle::geometry Bundle::util
    Ceres::ceres)
