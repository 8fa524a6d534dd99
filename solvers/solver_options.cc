#include "solvers/solver_options.h"

#include <cmath>

#include "libbundle/util/string_util.h"
#include "libbundle/util/validation.h"

namespace bundle {

const char* SolverTypeName(SolverType type) {
  return EnumToName(kSolverTypeNames, type);
}

const char* LmScalingName(LmScaling scaling) {
  return EnumToName(kLmScalingNames, scaling);
}

const char* LmDampingUpdateName(LmDampingUpdate update) {
  return EnumToName(kLmDampingUpdateNames, update);
}

const char* TrustRegionName(TrustRegion region) {
  return EnumToName(kTrustRegionNames, region);
}

const char* LineSearchTypeName(LineSearchType type) {
  return EnumToName(kLineSearchTypeNames, type);
}

const char* RobustStrategyName(RobustStrategy strategy) {
  return EnumToName(kRobustStrategyNames, strategy);
}

const char* LinearSolverTypeName(LinearSolverType type) {
  return EnumToName(kLinearSolverTypeNames, type);
}

const char* CeresMinimizerName(CeresMinimizer type) {
  return EnumToName(kCeresMinimizerNames, type);
}

const char* CeresLinearSolverName(CeresLinearSolver type) {
  return EnumToName(kCeresLinearSolverNames, type);
}

std::string SolverOptions::Name() const {
  if (robust == RobustStrategy::kLifting &&
      (type == SolverType::kGaussNewton ||
       type == SolverType::kLevenbergMarquardt)) {
    SolverOptions irls = *this;
    irls.robust = RobustStrategy::kIrls;
    return irls.Name() + "+lifting";
  }
  switch (type) {
    case SolverType::kLevenbergMarquardt:
      if (trust_region == TrustRegion::kDogleg) {
        return std::string("dogleg/") + LinearSolverTypeName(linear);
      }
      [[fallthrough]];
    case SolverType::kGaussNewton:
      return std::string(SolverTypeName(type)) + "/" +
             LinearSolverTypeName(linear) +
             (linear == LinearSolverType::kPcg && pcg_matrix_free
                  ? "(matrix_free)"
                  : "");
    case SolverType::kLbfgs:
      return "lbfgs";
    case SolverType::kGradientDescent:
    case SolverType::kBfgs:
    case SolverType::kNewton:
      return std::string(SolverTypeName(type)) + "/" +
             LineSearchTypeName(line_search);
    case SolverType::kCeres:
      return std::string("ceres/") + CeresMinimizerName(ceres_minimizer) + "/" +
             CeresLinearSolverName(ceres_linear_solver);
  }
  return "unknown";
}

namespace {

std::string Num(double v) { return FormatDouble(v, 6); }

}  // namespace

bool SolverOptions::Validate(std::string* error) const {
  if (max_iterations < 1) {
    return Fail(error, "solver.max_iterations = " +
                           std::to_string(max_iterations) + "; must be >= 1");
  }
  const std::pair<const char*, double> tolerances[] = {
      {"function_tolerance", function_tolerance},
      {"gradient_tolerance", gradient_tolerance},
      {"parameter_tolerance", parameter_tolerance},
      {"pcg_relative_tolerance", pcg_relative_tolerance}};
  for (const auto& [name, value] : tolerances) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return Fail(error, std::string("solver.") + name + " = " + Num(value) +
                             "; must be a finite number >= 0");
    }
  }
  if (pcg_max_iterations < 1) {
    return Fail(error, "solver.pcg_max_iterations = " +
                           std::to_string(pcg_max_iterations) +
                           "; must be >= 1");
  }
  if (!(lm_initial_lambda > 0.0) || !std::isfinite(lm_initial_lambda)) {
    return Fail(error, "solver.lm_initial_lambda = " + Num(lm_initial_lambda) +
                           "; must be a finite number > 0");
  }
  if (!(lm_min_diagonal > 0.0) || !(lm_max_diagonal >= lm_min_diagonal)) {
    return Fail(error,
                "solver.lm_min_diagonal = " + Num(lm_min_diagonal) +
                    ", solver.lm_max_diagonal = " + Num(lm_max_diagonal) +
                    "; must satisfy 0 < min <= max");
  }
  if (!(lm_min_relative_decrease >= 0.0 && lm_min_relative_decrease < 1.0)) {
    return Fail(error, "solver.lm_min_relative_decrease = " +
                           Num(lm_min_relative_decrease) +
                           "; must be in [0, 1)");
  }
  if (!(lm_geodesic_max_ratio > 0.0) || !std::isfinite(lm_geodesic_max_ratio)) {
    return Fail(error,
                "solver.lm_geodesic_max_ratio = " + Num(lm_geodesic_max_ratio) +
                    "; must be a finite number > 0");
  }
  if (!(lm_geodesic_step > 0.0 && lm_geodesic_step <= 1.0)) {
    return Fail(error, "solver.lm_geodesic_step = " + Num(lm_geodesic_step) +
                           "; must be in (0, 1]");
  }
  if (!(trust_region_initial_radius > 0.0) ||
      !std::isfinite(trust_region_initial_radius)) {
    return Fail(error, "solver.trust_region_initial_radius = " +
                           Num(trust_region_initial_radius) +
                           "; must be a finite number > 0");
  }
  // The dogleg mixes the Cauchy point with the exact Gauss-Newton step; a
  // truncated PCG solution is no such step.
  if (type == SolverType::kLevenbergMarquardt &&
      trust_region == TrustRegion::kDogleg &&
      linear == LinearSolverType::kPcg) {
    return Fail(error,
                "solver.trust_region = dogleg with solver.linear = pcg; the "
                "dogleg needs the exact Gauss-Newton step (cholmod | dense)");
  }
  if (type == SolverType::kLevenbergMarquardt &&
      trust_region == TrustRegion::kDogleg && lm_geodesic_acceleration) {
    return Fail(error,
                "solver.lm_geodesic_acceleration = true with "
                "solver.trust_region = dogleg; geodesic acceleration is for "
                "the levenberg_marquardt trust region only");
  }
  if (robust == RobustStrategy::kLifting && type != SolverType::kGaussNewton &&
      type != SolverType::kLevenbergMarquardt) {
    return Fail(error,
                std::string("solver.robust = lifting with solver.type = ") +
                    SolverTypeName(type) +
                    "; lifting is for gauss_newton | levenberg_marquardt");
  }
  if (!(line_search_sufficient_decrease > 0.0 &&
        line_search_sufficient_decrease < 0.5)) {
    return Fail(error, "solver.line_search_sufficient_decrease = " +
                           Num(line_search_sufficient_decrease) +
                           "; must be in (0, 0.5)");
  }
  if (!(line_search_curvature > line_search_sufficient_decrease &&
        line_search_curvature < 1.0)) {
    return Fail(error,
                "solver.line_search_curvature = " + Num(line_search_curvature) +
                    "; must be in (solver.line_search_sufficient_"
                    "decrease = " +
                    Num(line_search_sufficient_decrease) + ", 1)");
  }
  if (line_search_max_steps < 1) {
    return Fail(error, "solver.line_search_max_steps = " +
                           std::to_string(line_search_max_steps) +
                           "; must be >= 1");
  }
  if (lbfgs_memory < 1) {
    return Fail(error, "solver.lbfgs_memory = " + std::to_string(lbfgs_memory) +
                           "; must be >= 1");
  }
  if (!(lbfgs_armijo > 0.0 && lbfgs_armijo < 0.5)) {
    return Fail(error, "solver.lbfgs_armijo = " + Num(lbfgs_armijo) +
                           "; must be in (0, 0.5)");
  }
  if (lbfgs_max_line_search_steps < 1) {
    return Fail(error, "solver.lbfgs_max_line_search_steps = " +
                           std::to_string(lbfgs_max_line_search_steps) +
                           "; must be >= 1");
  }
  std::string loss_error;
  if (override_loss && !ValidateChild(loss.Validate(&loss_error),
                                      "solver.loss_", loss_error, error)) {
    return false;
  }
  if (num_threads < 0) {
    return Fail(error, "solver.num_threads = " + std::to_string(num_threads) +
                           "; must be >= 0 (0 = all)");
  }
  // Ceres' dogleg needs the exact Gauss-Newton step of a factorisation; it
  // refuses the iterative linear solvers at solve time.
  if (type == SolverType::kCeres &&
      ceres_minimizer == CeresMinimizer::kDogleg &&
      (ceres_linear_solver == CeresLinearSolver::kIterativeSchur ||
       ceres_linear_solver == CeresLinearSolver::kCgnr)) {
    return Fail(error, std::string("solver.ceres_minimizer = dogleg with "
                                   "solver.ceres_linear_solver = ") +
                           CeresLinearSolverName(ceres_linear_solver) +
                           "; dogleg needs a factorisation "
                           "(sparse_normal_cholesky, dense_schur, dense_qr); "
                           "use ceres_minimizer = lm for an iterative one");
  }
  return true;
}

}  // namespace bundle
