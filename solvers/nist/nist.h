// NIST StRD nonlinear regression problems (../shared/data/nist/README.md):
// reading the .dat files, fitting them with any solver of solver.h from both
// starting points, and scoring by the log relative error (LRE).
//
// The model comes from the file's own "Model:" section, parsed by
// expression.h and evaluated on jets, so any StRD file works. A model line
// "lhs = rhs + e" gives one residual per observation, r = lhs(data) -
// rhs(b, data) (e is the error term, read as 0); other lines "name = number"
// (Roszman1's pi) define constants.
#ifndef SOLVERS_NIST_NIST_H_
#define SOLVERS_NIST_NIST_H_

#include <string>
#include <vector>

#include "libbundle/util/status.h"
#include "solvers/nist/expression.h"
#include "solvers/solver_options.h"
#include "solvers/solver_summary.h"

namespace bundle {

struct NistProblem {
  std::string name;        // "Misra1a"
  std::string model_text;  // the model statement as in the file
  std::vector<std::string> parameter_names;  // b1 ... bn
  std::vector<std::string> columns;          // data columns, e.g. y x
  std::vector<std::vector<double>> starts;   // [start][parameter]
  std::vector<double> certified_values;
  std::vector<double> certified_std_dev;
  double certified_rss = 0.0;
  std::vector<std::vector<double>> data;  // [observation][column]
  Expression response;                    // lhs, over the data columns only
  Expression model;  // rhs, over parameters and data columns
  // Symbolic derivatives of the model (Expression::Derivative):
  // model_gradient[a] = dm/db_a, model_hessian[a][b] = d2m/db_a db_b.
  std::vector<Expression> model_gradient;
  std::vector<std::vector<Expression>> model_hessian;
};

// How the residuals' Jacobians are computed.
enum class NistDerivatives {
  kNumeric,    // Ridders-extrapolated central differences (nist.cc)
  kAutomatic,  // ceres::Jet forward-mode automatic differentiation
  kSymbolic,   // the differentiated syntax tree (model_gradient)
};
// "numeric", "auto", "symbolic".
const char* NistDerivativesName(NistDerivatives derivatives);
bool ParseNistDerivatives(const std::string& name,
                          NistDerivatives* derivatives);

// The residual r = response - model(b) of `observation` and its derivative
// row dr/db (size = number of parameters) at `parameters`, by `derivatives`.
// False when the evaluation fails.
bool EvaluateNistResidual(const NistProblem& problem, int observation,
                          const double* parameters, NistDerivatives derivatives,
                          double* residual, double* jacobian_row);

// Parses the text of a .dat file; `source` names it in errors
// ("Misra1a.dat:45: ...").
StatusOr<NistProblem> ParseNistProblem(const std::string& text,
                                       const std::string& source);
StatusOr<NistProblem> ReadNistProblem(const std::string& path);

// LRE = -log10(|value - certified| / |certified|) (absolute error when
// certified == 0), capped to [0, 15].
double LogRelativeError(double value, double certified);

struct NistFit {
  std::string name;
  int start = 0;  // 1-based, as in the file
  std::vector<double> parameters;
  double rss = 0.0;  // sum of squared residuals at the solution
  double min_lre = 0.0;
  bool solved = false;  // min_lre >= 4
  SolverSummary summary;
};

// Fits from starts[start - 1] with `options` (robust losses are ignored:
// NIST is plain least squares), the Jacobians by `derivatives`. Every
// residual also gives its symbolic second derivatives to Newton's method.
NistFit FitNistProblem(
    const NistProblem& problem, int start, const SolverOptions& options,
    NistDerivatives derivatives = NistDerivatives::kAutomatic);

// The options the nist command starts from for a solver type: tight
// tolerances, many iterations, the dense linear solver, Ceres DENSE_QR, and
// Levenberg-Marquardt's evaporation guard (lm_reject_evaporating_steps: the
// StRD models are plain least squares in unbounded parameters, where a step
// that leaves a parameter without effect ends the fit on a plateau).
SolverOptions NistSolverOptions(SolverType type);

}  // namespace bundle

#endif  // SOLVERS_NIST_NIST_H_
