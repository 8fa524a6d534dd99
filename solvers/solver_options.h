// Options of every solver behind the one interface (solver.h). Config keys
// map one-to-one to fields: `solver.<field>` (e.g. solver.type,
// solver.max_iterations, solver.loss, solver.loss_scale,
// solver.ceres_minimizer); the field list is VisitFields(SolverOptions&)
// in apps/option_fields.h.
#ifndef SOLVERS_SOLVER_OPTIONS_H_
#define SOLVERS_SOLVER_OPTIONS_H_

#include <string>
#include <vector>

#include "libbundle/util/enum_names.h"
#include "libbundle/util/status.h"
#include "solvers/robust_loss.h"

namespace bundle {

enum class SolverType {
  kGaussNewton,
  kLevenbergMarquardt,
  kLbfgs,
  kCeres,
  kGradientDescent,
  kNewton,
  kBfgs
};
// The damping matrix D of Levenberg-Marquardt's (H + lambda D) and the
// scaling of the dogleg trust region |D^(1/2) delta| <= radius.
enum class LmScaling {
  kMarquardt,  // diag(H) of the current iterate (Marquardt 1963)
  kMinpack,    // running max over iterations of diag(H) (More 1978)
  kIdentity,   // D = I (Levenberg 1944)
  // diag(H) of the current iterate, each entry at least lm_min_diagonal
  // times (1 + |J_j(x_0)|)^2, the initial column norm: Marquardt's scaling
  // in the columns scaled once at the start (Ceres' jacobi_scaling).
  kJacobi,
};
// How lambda changes after a step.
enum class LmDampingUpdate {
  kNielsen,    // accept: *max(1/3, 1-(2rho-1)^3), reject: *nu, nu *= 2
  kMarquardt,  // accept: /10, reject: *10
  kDelayedGratification,  // accept: /3, reject: *2 (Transtrum 2012)
};
enum class TrustRegion { kLevenbergMarquardt, kDogleg };
enum class LineSearchType { kArmijo, kWolfe };
// How the hand-written GN / LM handle robust losses.
enum class RobustStrategy {
  kIrls,     // weights sqrt(rho'(s)) fixed per linearisation (evaluator)
  kLifting,  // weights as variables (Zach 2014, lifting.cc)
};
enum class LinearSolverType { kPcg, kCholmod, kDense };
enum class CeresMinimizer { kLevenbergMarquardt, kDogleg };
enum class CeresLinearSolver {
  kSparseNormalCholesky,
  kDenseSchur,
  kIterativeSchur,
  kCgnr,
  kDenseQr
};

// The config names of each enum, in the order messages list them; the
// *Name functions below read these tables.
inline constexpr EnumName<SolverType> kSolverTypeNames[] = {
    {SolverType::kGaussNewton, "gauss_newton"},
    {SolverType::kLevenbergMarquardt, "levenberg_marquardt"},
    {SolverType::kLbfgs, "lbfgs"},
    {SolverType::kCeres, "ceres"},
    {SolverType::kGradientDescent, "gradient_descent"},
    {SolverType::kNewton, "newton"},
    {SolverType::kBfgs, "bfgs"}};
inline constexpr EnumName<LmScaling> kLmScalingNames[] = {
    {LmScaling::kMarquardt, "marquardt"},
    {LmScaling::kMinpack, "minpack"},
    {LmScaling::kIdentity, "identity"},
    {LmScaling::kJacobi, "jacobi"}};
inline constexpr EnumName<LmDampingUpdate> kLmDampingUpdateNames[] = {
    {LmDampingUpdate::kNielsen, "nielsen"},
    {LmDampingUpdate::kMarquardt, "marquardt"},
    {LmDampingUpdate::kDelayedGratification, "delayed_gratification"}};
inline constexpr EnumName<TrustRegion> kTrustRegionNames[] = {
    {TrustRegion::kLevenbergMarquardt, "levenberg_marquardt"},
    {TrustRegion::kDogleg, "dogleg"}};
inline constexpr EnumName<LineSearchType> kLineSearchTypeNames[] = {
    {LineSearchType::kArmijo, "armijo"}, {LineSearchType::kWolfe, "wolfe"}};
inline constexpr EnumName<RobustStrategy> kRobustStrategyNames[] = {
    {RobustStrategy::kIrls, "irls"}, {RobustStrategy::kLifting, "lifting"}};
inline constexpr EnumName<LinearSolverType> kLinearSolverTypeNames[] = {
    {LinearSolverType::kPcg, "pcg"},
    {LinearSolverType::kCholmod, "cholmod"},
    {LinearSolverType::kDense, "dense"}};
inline constexpr EnumName<CeresMinimizer> kCeresMinimizerNames[] = {
    {CeresMinimizer::kLevenbergMarquardt, "lm"},
    {CeresMinimizer::kDogleg, "dogleg"}};
inline constexpr EnumName<CeresLinearSolver> kCeresLinearSolverNames[] = {
    {CeresLinearSolver::kSparseNormalCholesky, "sparse_normal_cholesky"},
    {CeresLinearSolver::kDenseSchur, "dense_schur"},
    {CeresLinearSolver::kIterativeSchur, "iterative_schur"},
    {CeresLinearSolver::kCgnr, "cgnr"},
    {CeresLinearSolver::kDenseQr, "dense_qr"}};

// "gauss_newton", "levenberg_marquardt", "lbfgs", "ceres",
// "gradient_descent", "newton", "bfgs".
const char* SolverTypeName(SolverType type);
// "marquardt", "minpack", "identity", "jacobi".
const char* LmScalingName(LmScaling scaling);
// "nielsen", "marquardt", "delayed_gratification".
const char* LmDampingUpdateName(LmDampingUpdate update);
// "levenberg_marquardt", "dogleg".
const char* TrustRegionName(TrustRegion region);
// "armijo", "wolfe".
const char* LineSearchTypeName(LineSearchType type);
// "irls", "lifting".
const char* RobustStrategyName(RobustStrategy strategy);
// "pcg", "cholmod", "dense".
const char* LinearSolverTypeName(LinearSolverType type);
// "lm", "dogleg".
const char* CeresMinimizerName(CeresMinimizer type);
// "sparse_normal_cholesky", "dense_schur", "iterative_schur", "cgnr",
// "dense_qr".
const char* CeresLinearSolverName(CeresLinearSolver type);

struct SolverOptions {
  // Which minimiser.
  SolverType type = SolverType::kGaussNewton;
  // Linear solver of the hand-written Gauss-Newton / Levenberg-Marquardt.
  LinearSolverType linear = LinearSolverType::kPcg;
  // Outer iterations (GN/LM steps incl. rejected ones, L-BFGS iterations,
  // Ceres iterations).
  int max_iterations = 50;
  // Stop when |cost_old - cost_new| <= function_tolerance * cost_old.
  double function_tolerance = 1e-10;
  // Stop when max_i |gradient_i| <= gradient_tolerance (tangent space).
  double gradient_tolerance = 1e-12;
  // Stop when |step| <= parameter_tolerance * (|x| + parameter_tolerance).
  double parameter_tolerance = 1e-10;

  // PCG: iterations per linear solve and relative residual tolerance.
  int pcg_max_iterations = 100;
  double pcg_relative_tolerance = 1e-6;
  // PCG on J^T (J p) with the stored weighted Jacobian (true) instead of the
  // assembled block-sparse J^T J (false).
  bool pcg_matrix_free = false;

  // Levenberg-Marquardt: initial damping lambda (H + lambda D), where D is
  // diag(H) clamped to [lm_min_diagonal, lm_max_diagonal].
  double lm_initial_lambda = 1e-4;
  double lm_min_diagonal = 1e-6;
  double lm_max_diagonal = 1e32;
  // Steps with gain ratio below this are rejected.
  double lm_min_relative_decrease = 1e-3;
  // D of (H + lambda D); with the dogleg, the trust-region norm.
  LmScaling lm_scaling = LmScaling::kJacobi;
  LmDampingUpdate lm_damping_update = LmDampingUpdate::kNielsen;
  // Geodesic acceleration (Transtrum & Sethna 2012): the step is v + a/2
  // with a = -(H + lambda D)^-1 J^T r_vv, r_vv the second directional
  // derivative of the residuals along v by a finite difference of relative
  // length lm_geodesic_step; a step with 2|a|/|v| > lm_geodesic_max_ratio
  // (D-norms) is rejected. Plain least squares only: with a robust loss the
  // acceleration is off (the summary says so).
  bool lm_geodesic_acceleration = false;
  double lm_geodesic_max_ratio = 0.75;
  double lm_geodesic_step = 0.1;
  // Levenberg-Marquardt and dogleg: reject, like a step with a non-finite
  // cost, a step after which a parameter that moved the residuals no longer
  // does in double precision ("parameter evaporation", Transtrum, Machta &
  // Sethna 2011), i.e. sqrt((J^T J)_jj) m_j <= eps |r| with m_j the largest
  // |x_j| of the iterates and the trial point: the gradient and curvature in
  // x_j are then zero to rounding, so the solver would stop on that plateau
  // for good (BoxBOD's b2 from its start 1: one step to b2 = 84, where
  // exp(-b2 x) < 1e-36). Costs a linearisation per rejected step. Plain
  // least squares only, parameters on a manifold are not checked. Off by
  // default: in bundling a Jacobian column legitimately vanishes when every
  // residual of a point turns invalid (out of the image, no depth).
  bool lm_reject_evaporating_steps = false;
  // solver.type = levenberg_marquardt: damped steps (levenberg_marquardt) or
  // Powell's dogleg in the trust region |D^(1/2) delta| <= radius (dogleg;
  // needs an exact linear solver: cholmod or dense).
  TrustRegion trust_region = TrustRegion::kLevenbergMarquardt;
  // Dogleg: initial radius (in the D^(1/2)-scaled tangent norm).
  double trust_region_initial_radius = 1e4;

  // Line search of gradient_descent, newton and bfgs: Armijo backtracking
  // or the strong Wolfe conditions (bracketing and zoom, Nocedal & Wright
  // Alg. 3.5/3.6). Sufficient decrease c1, curvature c2 (Wolfe only), and
  // the most trial points per search.
  LineSearchType line_search = LineSearchType::kWolfe;
  double line_search_sufficient_decrease = 1e-4;
  double line_search_curvature = 0.9;
  int line_search_max_steps = 40;

  // L-BFGS: number of correction pairs kept.
  int lbfgs_memory = 10;
  // Armijo sufficient-decrease constant of the backtracking line search.
  double lbfgs_armijo = 1e-4;
  // Maximum step halvings per line search.
  int lbfgs_max_line_search_steps = 40;

  // Robust losses in gauss_newton / levenberg_marquardt: IRLS, or lifting
  // for the non-convex kernels (cauchy, tukey) on blocks with a block loss;
  // huber, l2 and per-residual (dense) blocks keep IRLS in the same solve.
  RobustStrategy robust = RobustStrategy::kIrls;
  // Robust loss for every residual block; "problem" keeps each block's own.
  bool override_loss = false;  // solver.loss != problem
  RobustLoss loss;             // solver.loss, solver.loss_scale

  // Threads for evaluation and linear algebra; 0 = all.
  int num_threads = 0;

  // Ceres backend.
  CeresMinimizer ceres_minimizer = CeresMinimizer::kLevenbergMarquardt;
  CeresLinearSolver ceres_linear_solver =
      CeresLinearSolver::kSparseNormalCholesky;

  // A short description, e.g. "gauss_newton/pcg".
  std::string Name() const;
  // Checks every field; the message names the key, e.g.
  // "solver.max_iterations = 0; must be >= 1".
  bool Validate(std::string* error) const;
};

}  // namespace bundle

#endif  // SOLVERS_SOLVER_OPTIONS_H_
