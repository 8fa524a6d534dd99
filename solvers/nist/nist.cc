#include "solvers/nist/nist.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>

#include <ceres/dynamic_autodiff_cost_function.h>

#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"
#include "solvers/nlls_problem.h"
#include "solvers/solver.h"

namespace bundle {
namespace {

constexpr int kJetStride = 4;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool IsIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])))) {
    return false;
  }
  return std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_';
  });
}

// One observation's residual r = response - model(b).
struct NistResidual {
  NistResidual(const NistProblem* problem, int observation)
      : problem(problem), observation(observation) {
    const std::vector<double>& row = problem->data[observation];
    response = problem->response.Evaluate<double>(nullptr, row.data());
  }
  template <typename T>
  bool operator()(T const* const* parameters, T* residual) const {
    residual[0] =
        T(response) - problem->model.Evaluate<T>(
                          parameters[0], problem->data[observation].data());
    return true;
  }
  const NistProblem* problem;
  int observation;
  double response = 0.0;
};

// The residual with the symbolic derivatives of the model.
class SymbolicNistCost final : public ceres::CostFunction {
 public:
  SymbolicNistCost(const NistProblem* problem, int observation)
      : residual_(problem, observation) {
    mutable_parameter_block_sizes()->push_back(
        static_cast<int>(problem->parameter_names.size()));
    set_num_residuals(1);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const NistProblem& p = *residual_.problem;
    const double* row = p.data[residual_.observation].data();
    residuals[0] =
        residual_.response - p.model.Evaluate<double>(parameters[0], row);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (size_t a = 0; a < p.model_gradient.size(); ++a) {
        jacobians[0][a] =
            -p.model_gradient[a].Evaluate<double>(parameters[0], row);
      }
    }
    return true;
  }

 private:
  NistResidual residual_;
};

// The residual with derivatives by Ridders' method (Numerical Recipes'
// dfridr): central differences at steps h0 / 1.4^k, k = 0..kLevels - 1,
// extrapolated in a Neville tableau, keeping the estimate with the smallest
// error and stopping when the error grows. h0 = 1e-3 |b_a| (1e-3 at
// b_a = 0): relative, since StRD parameters run from 1e-7 (Hahn1's b7) to
// 1e4, and an absolute floor of 1e-6 was as large as b7 itself (d/db7 off by
// 16% at Hahn1's start 1).
// (Ceres' RIDDERS with its default 1e-2 relative step got d/db3 of Eckerle4
// wrong in the tails of the peak, and no single initial step of it served
// every model.)
class NumericNistCost final : public ceres::CostFunction {
 public:
  NumericNistCost(const NistProblem* problem, int observation)
      : residual_(problem, observation) {
    mutable_parameter_block_sizes()->push_back(
        static_cast<int>(problem->parameter_names.size()));
    set_num_residuals(1);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int n = parameter_block_sizes()[0];
    if (!residual_(parameters, residuals)) return false;
    if (jacobians == nullptr || jacobians[0] == nullptr) return true;
    std::vector<double> b(parameters[0], parameters[0] + n);
    auto r = [&](int a, double value) {
      const double saved = b[a];
      b[a] = value;
      const double* blocks[1] = {b.data()};
      double out = 0.0;
      residual_(blocks, &out);
      b[a] = saved;
      return out;
    };
    constexpr int kLevels = 12;
    constexpr double kShrink = 1.4;
    for (int a = 0; a < n; ++a) {
      const double x = parameters[0][a];
      double h = x != 0.0 ? 1e-3 * std::abs(x) : 1e-3;
      double table[kLevels][kLevels];
      table[0][0] = (r(a, x + h) - r(a, x - h)) / (2.0 * h);
      double best = table[0][0];
      double best_error = std::numeric_limits<double>::infinity();
      for (int i = 1; i < kLevels; ++i) {
        h /= kShrink;
        table[0][i] = (r(a, x + h) - r(a, x - h)) / (2.0 * h);
        double factor = kShrink * kShrink;
        for (int j = 1; j <= i; ++j) {
          table[j][i] =
              (table[j - 1][i] * factor - table[j - 1][i - 1]) / (factor - 1.0);
          factor *= kShrink * kShrink;
          const double error =
              std::max(std::abs(table[j][i] - table[j - 1][i]),
                       std::abs(table[j][i] - table[j - 1][i - 1]));
          if (error <= best_error) {
            best_error = error;
            best = table[j][i];
          }
        }
        if (std::abs(table[i][i] - table[i - 1][i - 1]) >= 2.0 * best_error) {
          break;
        }
      }
      jacobians[0][a] = best;
    }
    return std::isfinite(residuals[0]);
  }

 private:
  NistResidual residual_;
};

ceres::CostFunction* CreateNistCost(const NistProblem* problem, int observation,
                                    NistDerivatives derivatives) {
  const int n = static_cast<int>(problem->parameter_names.size());
  switch (derivatives) {
    case NistDerivatives::kNumeric:
      return new NumericNistCost(problem, observation);
    case NistDerivatives::kSymbolic:
      return new SymbolicNistCost(problem, observation);
    case NistDerivatives::kAutomatic:
      break;
  }
  auto* cost = new ceres::DynamicAutoDiffCostFunction<NistResidual, kJetStride>(
      new NistResidual(problem, observation));
  cost->AddParameterBlock(n);
  cost->SetNumResiduals(1);
  return cost;
}

// One observation as a term: the Jacobian by the chosen derivatives, the
// second derivatives always symbolic (for Newton).
class NistTerm final : public ResidualTerm {
 public:
  NistTerm(const NistProblem* problem, int observation,
           NistDerivatives derivatives)
      : problem_(problem),
        observation_(observation),
        derivatives_(derivatives),
        cost_(CreateNistCost(problem, observation, derivatives)) {}
  int NumResiduals() const override { return 1; }
  bool Evaluate(const double* const* parameters, double* residuals,
                double* const* jacobians) const override {
    return cost_->Evaluate(parameters, residuals,
                           const_cast<double**>(jacobians));
  }
  bool EvaluateResidualHessians(const double* const* parameters,
                                double* hessians) const override {
    const int n = static_cast<int>(problem_->parameter_names.size());
    const double* row = problem_->data[observation_].data();
    for (int a = 0; a < n; ++a) {
      for (int b = a; b < n; ++b) {
        const double h =
            -problem_->model_hessian[a][b].Evaluate<double>(parameters[0], row);
        hessians[a * n + b] = h;
        hessians[b * n + a] = h;
      }
    }
    return true;
  }
  ceres::CostFunction* CreateCeresCostFunction() const override {
    return CreateNistCost(problem_, observation_, derivatives_);
  }

 private:
  const NistProblem* problem_;
  int observation_;
  NistDerivatives derivatives_;
  std::unique_ptr<ceres::CostFunction> cost_;
};

}  // namespace

StatusOr<NistProblem> ParseNistProblem(const std::string& text,
                                       const std::string& source) {
  const std::vector<std::string> lines = Split(text, '\n');
  auto error = [&](size_t line, const std::string& what) {
    return DataError(source + ":" + std::to_string(line + 1) + ": " + what);
  };
  NistProblem problem;
  {
    std::string base = source.substr(source.find_last_of('/') + 1);
    problem.name = base.substr(0, base.find('.'));
  }
  // "Data   (lines 61 to 310)" in the File Format header.
  long long data_first = -1;
  long long data_last = -1;
  size_t model_line = lines.size();
  size_t starting_line = lines.size();
  size_t rss_line = lines.size();
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string line(Trim(lines[i]));
    const std::string lower = Lower(line);
    if (data_first < 0 && lower.rfind("data", 0) == 0 &&
        lower.find("(lines") != std::string::npos) {
      const size_t open = lower.find("(lines");
      const std::vector<std::string> words =
          SplitWhitespace(lower.substr(open + 6));
      if (words.size() < 3 || !ParseInt(words[0], &data_first) ||
          words[1] != "to" ||
          !ParseInt(Trim(words[2]).substr(0, words[2].find(')')), &data_last)) {
        return error(i, "cannot read the data line range in '" + line + "'");
      }
    }
    if (model_line == lines.size() && lower.rfind("model:", 0) == 0) {
      model_line = i;
    }
    if (model_line < lines.size() && starting_line == lines.size() &&
        lower.find("starting values") != std::string::npos) {
      starting_line = i;
    }
    if (lower.rfind("residual sum of squares:", 0) == 0) rss_line = i;
  }
  if (data_first < 2 || data_last < data_first) {
    return DataError(source + ": no valid 'Data (lines A to B)' header");
  }
  size_t num_lines = lines.size();
  while (num_lines > 0 && Trim(lines[num_lines - 1]).empty()) --num_lines;
  if (data_last > static_cast<long long>(num_lines)) {
    return error(num_lines, "file ends at line " + std::to_string(num_lines) +
                                "; the header promises data on lines " +
                                std::to_string(data_first) + " to " +
                                std::to_string(data_last));
  }
  if (model_line == lines.size() || starting_line == lines.size()) {
    return DataError(source +
                     ": no 'Model:' section followed by 'Starting values'");
  }
  if (rss_line == lines.size()) {
    return DataError(source + ": no 'Residual Sum of Squares:' line");
  }
  {
    const std::string line(Trim(lines[rss_line]));
    const std::vector<std::string> words = SplitWhitespace(line);
    if (words.empty() || !ParseDouble(words.back(), &problem.certified_rss)) {
      return error(rss_line, "cannot read the residual sum of squares");
    }
  }
  // Parameters: "b1 = start1 start2 certified std_dev" lines after the
  // "Starting values" header, up to the residual sum of squares.
  problem.starts.assign(2, {});
  for (size_t i = starting_line + 1; i < rss_line; ++i) {
    const std::vector<std::string> words = SplitWhitespace(lines[i]);
    if (words.size() < 2 || words[1] != "=" || !IsIdentifier(words[0]))
      continue;
    if (words.size() < 6) {
      return error(i, "expected 'name = start1 start2 certified std_dev'");
    }
    double values[4];
    for (int k = 0; k < 4; ++k) {
      if (!ParseDouble(words[2 + k], &values[k])) {
        return error(i, "'" + words[2 + k] + "' is not a number");
      }
    }
    problem.parameter_names.push_back(words[0]);
    problem.starts[0].push_back(values[0]);
    problem.starts[1].push_back(values[1]);
    problem.certified_values.push_back(values[2]);
    problem.certified_std_dev.push_back(values[3]);
  }
  if (problem.parameter_names.empty()) {
    return error(starting_line, "no parameter lines 'b1 = ...' follow");
  }
  // Column names: the "Data:" line just before the data.
  {
    const size_t header = static_cast<size_t>(data_first - 2);
    const std::vector<std::string> words = SplitWhitespace(lines[header]);
    if (words.size() < 2 || Lower(words[0]) != "data:") {
      return error(header, "expected 'Data:  y  x ...' naming the columns");
    }
    problem.columns.assign(words.begin() + 1, words.end());
  }
  for (long long i = data_first - 1; i < data_last; ++i) {
    const std::vector<std::string> words = SplitWhitespace(lines[i]);
    if (words.size() != problem.columns.size()) {
      return error(i, "expected " + std::to_string(problem.columns.size()) +
                          " numbers, got " + std::to_string(words.size()));
    }
    std::vector<double> row(words.size());
    for (size_t k = 0; k < words.size(); ++k) {
      if (!ParseDouble(words[k], &row[k]) || !std::isfinite(row[k])) {
        return error(i, "'" + words[k] + "' is not a finite number");
      }
    }
    problem.data.push_back(std::move(row));
  }
  // Model statements: lines of the section after the class line; a line with
  // '=' starts a statement, other lines continue it.
  std::vector<std::pair<size_t, std::string>> statements;
  for (size_t i = model_line + 1; i < starting_line; ++i) {
    const std::string line(Trim(lines[i]));
    if (line.empty()) continue;
    if (Lower(line).find("parameters") != std::string::npos &&
        line.find('=') == std::string::npos) {
      continue;
    }
    if (line.find('=') != std::string::npos || statements.empty()) {
      statements.emplace_back(i, line);
    } else {
      statements.back().second += " " + line;
    }
  }
  std::map<std::string, double> constants;
  constants["e"] = 0.0;  // the error term of "... + e"
  int model_statement = -1;
  for (size_t s = 0; s < statements.size(); ++s) {
    const std::string& statement = statements[s].second;
    const size_t eq = statement.find('=');
    if (eq == std::string::npos) {
      return error(statements[s].first,
                   "model line without '=': '" + statement + "'");
    }
    const std::string lhs(Trim(statement.substr(0, eq)));
    const std::string rhs(Trim(statement.substr(eq + 1)));
    const bool is_column =
        std::find(problem.columns.begin(), problem.columns.end(), lhs) !=
        problem.columns.end();
    if (IsIdentifier(lhs) && !is_column) {
      auto value = Expression::Parse(rhs, {}, {}, constants);
      if (value.ok() && !value->DependsOnParameters()) {
        constants[lhs] = value->Evaluate<double>(nullptr, nullptr);
        continue;
      }
    }
    if (model_statement >= 0) {
      return error(statements[s].first,
                   "a second model statement: '" + statement + "'");
    }
    model_statement = static_cast<int>(s);
  }
  if (model_statement < 0) {
    return error(model_line, "no model statement 'y = ...'");
  }
  {
    const auto& [line, statement] = statements[model_statement];
    problem.model_text = statement;
    const size_t eq = statement.find('=');
    auto response =
        Expression::Parse(std::string(Trim(statement.substr(0, eq))), {},
                          problem.columns, constants);
    if (!response.ok()) return error(line, response.status().message());
    auto model =
        Expression::Parse(std::string(Trim(statement.substr(eq + 1))),
                          problem.parameter_names, problem.columns, constants);
    if (!model.ok()) return error(line, model.status().message());
    problem.response = std::move(response).value();
    problem.model = std::move(model).value();
  }
  const int n = static_cast<int>(problem.parameter_names.size());
  for (int a = 0; a < n; ++a) {
    problem.model_gradient.push_back(problem.model.Derivative(a));
  }
  problem.model_hessian.assign(n, std::vector<Expression>(n));
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) {
      problem.model_hessian[a][b] = problem.model_gradient[a].Derivative(b);
      if (b != a) problem.model_hessian[b][a] = problem.model_hessian[a][b];
    }
  }
  return problem;
}

StatusOr<NistProblem> ReadNistProblem(const std::string& path) {
  StatusOr<std::string> text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  return ParseNistProblem(*text, path);
}

double LogRelativeError(double value, double certified) {
  const double error = certified != 0.0
                           ? std::abs(value - certified) / std::abs(certified)
                           : std::abs(value);
  if (!std::isfinite(value)) return 0.0;
  if (error == 0.0) return 15.0;
  return std::clamp(-std::log10(error), 0.0, 15.0);
}

const char* NistDerivativesName(NistDerivatives derivatives) {
  switch (derivatives) {
    case NistDerivatives::kNumeric:
      return "numeric";
    case NistDerivatives::kAutomatic:
      return "auto";
    case NistDerivatives::kSymbolic:
      return "symbolic";
  }
  return "unknown";
}

bool ParseNistDerivatives(const std::string& name,
                          NistDerivatives* derivatives) {
  for (NistDerivatives d :
       {NistDerivatives::kNumeric, NistDerivatives::kAutomatic,
        NistDerivatives::kSymbolic}) {
    if (name == NistDerivativesName(d)) {
      *derivatives = d;
      return true;
    }
  }
  return false;
}

bool EvaluateNistResidual(const NistProblem& problem, int observation,
                          const double* parameters, NistDerivatives derivatives,
                          double* residual, double* jacobian_row) {
  const std::unique_ptr<ceres::CostFunction> cost(
      CreateNistCost(&problem, observation, derivatives));
  const double* blocks[1] = {parameters};
  double* jacobians[1] = {jacobian_row};
  return cost->Evaluate(blocks, residual, jacobians);
}

NistFit FitNistProblem(const NistProblem& problem, int start,
                       const SolverOptions& options,
                       NistDerivatives derivatives) {
  CHECK(start >= 1 && start <= static_cast<int>(problem.starts.size()));
  NistFit fit;
  fit.name = problem.name;
  fit.start = start;
  fit.parameters = problem.starts[start - 1];
  NllsProblem nlls;
  const int block = nlls.AddParameterBlock(
      fit.parameters.data(), static_cast<int>(fit.parameters.size()));
  for (int i = 0; i < static_cast<int>(problem.data.size()); ++i) {
    nlls.AddResidualBlock(std::make_unique<NistTerm>(&problem, i, derivatives),
                          {block});
  }
  SolverOptions plain = options;
  plain.override_loss = false;
  fit.summary = Solve(plain, &nlls);
  fit.rss = 2.0 * fit.summary.final_cost;
  fit.min_lre = 15.0;
  for (size_t k = 0; k < fit.parameters.size(); ++k) {
    fit.min_lre = std::min(
        fit.min_lre,
        LogRelativeError(fit.parameters[k], problem.certified_values[k]));
  }
  fit.solved = fit.min_lre >= 4.0;
  return fit;
}

SolverOptions NistSolverOptions(SolverType type) {
  SolverOptions options;
  options.type = type;
  options.linear = LinearSolverType::kDense;
  const bool first_order = type == SolverType::kLbfgs ||
                           type == SolverType::kGradientDescent ||
                           type == SolverType::kBfgs;
  options.max_iterations = first_order ? 20000 : 1000;
  options.function_tolerance = 1e-15;
  options.gradient_tolerance = 1e-20;
  options.parameter_tolerance = 1e-15;
  options.lm_reject_evaporating_steps = true;
  options.ceres_minimizer = CeresMinimizer::kLevenbergMarquardt;
  options.ceres_linear_solver = CeresLinearSolver::kDenseQr;
  options.num_threads = 1;
  return options;
}

}  // namespace bundle
