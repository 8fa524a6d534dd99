#include "solvers/solver_options.h"

#include <cmath>
#include <functional>
#include <map>

#include "libbundle/util/string_util.h"

namespace bundle {

const char* SolverTypeName(SolverType type) {
  switch (type) {
    case SolverType::kGaussNewton:
      return "gauss_newton";
    case SolverType::kLevenbergMarquardt:
      return "levenberg_marquardt";
    case SolverType::kLbfgs:
      return "lbfgs";
    case SolverType::kCeres:
      return "ceres";
    case SolverType::kGradientDescent:
      return "gradient_descent";
    case SolverType::kNewton:
      return "newton";
    case SolverType::kBfgs:
      return "bfgs";
  }
  return "unknown";
}

const char* LmScalingName(LmScaling scaling) {
  switch (scaling) {
    case LmScaling::kMarquardt:
      return "marquardt";
    case LmScaling::kMinpack:
      return "minpack";
    case LmScaling::kIdentity:
      return "identity";
    case LmScaling::kJacobi:
      return "jacobi";
  }
  return "unknown";
}

const char* LmDampingUpdateName(LmDampingUpdate update) {
  switch (update) {
    case LmDampingUpdate::kNielsen:
      return "nielsen";
    case LmDampingUpdate::kMarquardt:
      return "marquardt";
    case LmDampingUpdate::kDelayedGratification:
      return "delayed_gratification";
  }
  return "unknown";
}

const char* TrustRegionName(TrustRegion region) {
  return region == TrustRegion::kDogleg ? "dogleg" : "levenberg_marquardt";
}

const char* LineSearchTypeName(LineSearchType type) {
  return type == LineSearchType::kWolfe ? "wolfe" : "armijo";
}

const char* RobustStrategyName(RobustStrategy strategy) {
  return strategy == RobustStrategy::kLifting ? "lifting" : "irls";
}

const char* LinearSolverTypeName(LinearSolverType type) {
  switch (type) {
    case LinearSolverType::kPcg:
      return "pcg";
    case LinearSolverType::kCholmod:
      return "cholmod";
    case LinearSolverType::kDense:
      return "dense";
  }
  return "unknown";
}

const char* CeresMinimizerName(CeresMinimizer type) {
  return type == CeresMinimizer::kDogleg ? "dogleg" : "lm";
}

const char* CeresLinearSolverName(CeresLinearSolver type) {
  switch (type) {
    case CeresLinearSolver::kSparseNormalCholesky:
      return "sparse_normal_cholesky";
    case CeresLinearSolver::kDenseSchur:
      return "dense_schur";
    case CeresLinearSolver::kIterativeSchur:
      return "iterative_schur";
    case CeresLinearSolver::kCgnr:
      return "cgnr";
    case CeresLinearSolver::kDenseQr:
      return "dense_qr";
  }
  return "unknown";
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

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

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
  if (override_loss && !loss.Validate("solver.loss", error)) return false;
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

namespace {

template <typename Enum>
Status ParseEnum(const std::string& key, const std::string& value,
                 std::initializer_list<Enum> values,
                 const std::function<const char*(Enum)>& name, Enum* out) {
  std::string allowed;
  for (Enum e : values) {
    if (value == name(e)) {
      *out = e;
      return Status::Ok();
    }
    allowed += (allowed.empty() ? "" : " | ") + std::string(name(e));
  }
  return InvalidArgument("solver." + key + " = '" + value +
                         "'; allowed values: " + allowed);
}

Status ParseIntValue(const std::string& key, const std::string& value,
                     int* out) {
  long long parsed = 0;
  if (!ParseInt(value, &parsed)) {
    return InvalidArgument("solver." + key + " = '" + value +
                           "'; must be an integer");
  }
  *out = static_cast<int>(parsed);
  return Status::Ok();
}

Status ParseDoubleValue(const std::string& key, const std::string& value,
                        double* out) {
  if (!ParseDouble(value, out)) {
    return InvalidArgument("solver." + key + " = '" + value +
                           "'; must be a number");
  }
  return Status::Ok();
}

Status ParseBoolValue(const std::string& key, const std::string& value,
                      bool* out) {
  if (value == "true" || value == "1") {
    *out = true;
  } else if (value == "false" || value == "0") {
    *out = false;
  } else {
    return InvalidArgument("solver." + key + " = '" + value +
                           "'; allowed values: true | false");
  }
  return Status::Ok();
}

using Setter = std::function<Status(const std::string&, const std::string&,
                                    SolverOptions*)>;

const std::map<std::string, Setter>& Setters() {
  static const auto* setters = new std::map<std::string, Setter>{
      {"type",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseEnum<SolverType>(
             k, v,
             {SolverType::kGaussNewton, SolverType::kLevenbergMarquardt,
              SolverType::kLbfgs, SolverType::kCeres,
              SolverType::kGradientDescent, SolverType::kNewton,
              SolverType::kBfgs},
             SolverTypeName, &o->type);
       }},
      {"linear",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseEnum<LinearSolverType>(
             k, v,
             {LinearSolverType::kPcg, LinearSolverType::kCholmod,
              LinearSolverType::kDense},
             LinearSolverTypeName, &o->linear);
       }},
      {"lm_scaling",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseEnum<LmScaling>(
             k, v,
             {LmScaling::kMarquardt, LmScaling::kMinpack, LmScaling::kIdentity,
              LmScaling::kJacobi},
             LmScalingName, &o->lm_scaling);
       }},
      {"lm_damping_update",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseEnum<LmDampingUpdate>(
             k, v,
             {LmDampingUpdate::kNielsen, LmDampingUpdate::kMarquardt,
              LmDampingUpdate::kDelayedGratification},
             LmDampingUpdateName, &o->lm_damping_update);
       }},
      {"trust_region",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseEnum<TrustRegion>(
             k, v, {TrustRegion::kLevenbergMarquardt, TrustRegion::kDogleg},
             TrustRegionName, &o->trust_region);
       }},
      {"line_search",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseEnum<LineSearchType>(
             k, v, {LineSearchType::kArmijo, LineSearchType::kWolfe},
             LineSearchTypeName, &o->line_search);
       }},
      {"robust",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseEnum<RobustStrategy>(
             k, v, {RobustStrategy::kIrls, RobustStrategy::kLifting},
             RobustStrategyName, &o->robust);
       }},
      {"lm_geodesic_acceleration",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseBoolValue(k, v, &o->lm_geodesic_acceleration);
       }},
      {"ceres_minimizer",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseEnum<CeresMinimizer>(
             k, v,
             {CeresMinimizer::kLevenbergMarquardt, CeresMinimizer::kDogleg},
             CeresMinimizerName, &o->ceres_minimizer);
       }},
      {"ceres_linear_solver",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseEnum<CeresLinearSolver>(
             k, v,
             {CeresLinearSolver::kSparseNormalCholesky,
              CeresLinearSolver::kDenseSchur,
              CeresLinearSolver::kIterativeSchur, CeresLinearSolver::kCgnr,
              CeresLinearSolver::kDenseQr},
             CeresLinearSolverName, &o->ceres_linear_solver);
       }},
      {"loss",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         if (v == "problem") {
           o->override_loss = false;
           return Status::Ok();
         }
         if (!ParseLossType(v, &o->loss.type)) {
           return InvalidArgument(
               "solver.loss = '" + v +
               "'; allowed values: problem | l2 | huber | cauchy | tukey");
         }
         o->override_loss = true;
         return Status::Ok();
       }},
      {"loss_scale",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseDoubleValue(k, v, &o->loss.scale);
       }},
      {"pcg_matrix_free",
       [](const std::string& k, const std::string& v, SolverOptions* o) {
         return ParseBoolValue(k, v, &o->pcg_matrix_free);
       }},
#define BUNDLE_INT_OPTION(name)                                           \
  {                                                                       \
#name, [](const std::string& k, const std::string& v,                 \
              SolverOptions* o) { return ParseIntValue(k, v, &o->name); } \
  }
#define BUNDLE_DOUBLE_OPTION(name)                                           \
  {                                                                          \
#name, [](const std::string& k, const std::string& v,                    \
              SolverOptions* o) { return ParseDoubleValue(k, v, &o->name); } \
  }
      BUNDLE_INT_OPTION(max_iterations),
      BUNDLE_DOUBLE_OPTION(function_tolerance),
      BUNDLE_DOUBLE_OPTION(gradient_tolerance),
      BUNDLE_DOUBLE_OPTION(parameter_tolerance),
      BUNDLE_INT_OPTION(pcg_max_iterations),
      BUNDLE_DOUBLE_OPTION(pcg_relative_tolerance),
      BUNDLE_DOUBLE_OPTION(lm_initial_lambda),
      BUNDLE_DOUBLE_OPTION(lm_min_diagonal),
      BUNDLE_DOUBLE_OPTION(lm_max_diagonal),
      BUNDLE_DOUBLE_OPTION(lm_min_relative_decrease),
      BUNDLE_DOUBLE_OPTION(lm_geodesic_max_ratio),
      BUNDLE_DOUBLE_OPTION(lm_geodesic_step),
      BUNDLE_DOUBLE_OPTION(trust_region_initial_radius),
      BUNDLE_DOUBLE_OPTION(line_search_sufficient_decrease),
      BUNDLE_DOUBLE_OPTION(line_search_curvature),
      BUNDLE_INT_OPTION(line_search_max_steps),
      BUNDLE_INT_OPTION(lbfgs_memory),
      BUNDLE_DOUBLE_OPTION(lbfgs_armijo),
      BUNDLE_INT_OPTION(lbfgs_max_line_search_steps),
      BUNDLE_INT_OPTION(num_threads),
#undef BUNDLE_INT_OPTION
#undef BUNDLE_DOUBLE_OPTION
  };
  return *setters;
}

}  // namespace

Status SetSolverOption(const std::string& key, const std::string& value,
                       SolverOptions* options) {
  const std::string name = key.rfind("solver.", 0) == 0 ? key.substr(7) : key;
  const auto it = Setters().find(name);
  if (it == Setters().end()) {
    std::string keys;
    for (const auto& [k, setter] : Setters()) keys += " " + k;
    return InvalidArgument("unknown key solver." + name +
                           "; known keys:" + keys);
  }
  return it->second(name, std::string(Trim(value)), options);
}

std::vector<std::string> SolverOptionKeys() {
  std::vector<std::string> keys;
  for (const auto& [k, setter] : Setters()) keys.push_back(k);
  return keys;
}

}  // namespace bundle
