// A small arithmetic expression language, parsed once and evaluated on
// doubles or ceres::Jet (autodiff) — enough for the "Model:" lines of NIST
// StRD files, e.g. "b1*(1-exp[-b2*x])", "b1 * (b2+x)**(-1/b3)",
// "b1 - b2*x - arctan[b3/(x-b4)]/pi".
//
// Grammar (precedence low to high; ** and ^ are right-associative and bind
// tighter than unary minus, so -x**2 = -(x**2)):
//   expr    := term (('+' | '-') term)*
//   term    := unary (('*' | '/') unary)*
//   unary   := ('-' | '+') unary | power
//   power   := primary (('**' | '^') unary)?
//   primary := number | name | function '(' expr ')' | '(' expr ')'
// Brackets may be ( ), [ ] or { }. Functions: exp, log (natural), log10,
// sqrt, sin, cos, tan, atan / arctan. Names are looked up first among the
// parameters, then the data variables, then the constants (pi is predefined);
// any other name is an error naming it.
#ifndef SOLVERS_NIST_EXPRESSION_H_
#define SOLVERS_NIST_EXPRESSION_H_

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <ceres/jet.h>

#include "libbundle/util/status.h"

namespace bundle {

class Expression {
 public:
  // Parses `text`. `parameters` and `variables` give the names of the
  // parameter and data-variable slots (their order is the evaluation order);
  // `constants` adds named values (e.g. from "pi = 3.14159" lines).
  static StatusOr<Expression> Parse(
      const std::string& text, const std::vector<std::string>& parameters,
      const std::vector<std::string>& variables,
      const std::map<std::string, double>& constants = {});

  // Value at parameters[i] (one per parameter name) and variables[j].
  template <typename T>
  T Evaluate(const T* parameters, const double* variables) const {
    return EvaluateNode<T>(root_, parameters, variables);
  }
  // Whether the value depends on any parameter.
  bool DependsOnParameters() const { return !nodes_[root_].constant; }

  // Symbolic differentiation: d(this)/d(parameter `parameter`) as a new
  // expression over the same parameter and variable slots, built by the
  // chain rule on the syntax tree and simplified as it is built: operations
  // on numbers are folded, x + 0, x - 0, x * 1, x / 1, x ** 1 give x, x * 0
  // and 0 / x give 0, x ** 0 gives 1, -(-x) gives x, x + (-y) gives x - y
  // and x - (-y) gives x + y. A power with an
  // exponent free of parameters uses e x**(e-1) x', any other
  // x**y (y' log x + y x' / x). CHECK-fails on a parameter out of range.
  Expression Derivative(int parameter) const;
  // Nodes reachable from the root (the size of the simplified tree).
  int NumNodes() const;
  // Fully bracketed text, e.g. "(b1 * exp((-(b2 * x))))", with the slot
  // names given (p0.. / v0.. for missing names).
  std::string ToString(const std::vector<std::string>& parameters = {},
                       const std::vector<std::string>& variables = {}) const;

 private:
  enum class Op {
    kNumber,
    kParameter,
    kVariable,
    kNegate,
    kAdd,
    kSubtract,
    kMultiply,
    kDivide,
    kPower,
    kExp,
    kLog,
    kLog10,
    kSqrt,
    kSin,
    kCos,
    kTan,
    kAtan
  };
  struct Node {
    Op op = Op::kNumber;
    double value = 0.0;
    int index = 0;  // parameter / variable slot
    int left = -1;
    int right = -1;
    bool constant = true;  // independent of the parameters
  };
  friend class ExpressionParser;
  friend class ExpressionDifferentiator;

  // Appends `node` with its `constant` flag from its op and children.
  int AddNode(Node node);

  template <typename T>
  T EvaluateNode(int id, const T* p, const double* v) const {
    using std::atan;
    using std::cos;
    using std::exp;
    using std::log;
    using std::pow;
    using std::sin;
    using std::sqrt;
    using std::tan;
    const Node& n = nodes_[id];
    switch (n.op) {
      case Op::kNumber:
        return T(n.value);
      case Op::kParameter:
        return p[n.index];
      case Op::kVariable:
        return T(v[n.index]);
      case Op::kNegate:
        return -EvaluateNode<T>(n.left, p, v);
      case Op::kAdd:
        return EvaluateNode<T>(n.left, p, v) + EvaluateNode<T>(n.right, p, v);
      case Op::kSubtract:
        return EvaluateNode<T>(n.left, p, v) - EvaluateNode<T>(n.right, p, v);
      case Op::kMultiply:
        return EvaluateNode<T>(n.left, p, v) * EvaluateNode<T>(n.right, p, v);
      case Op::kDivide:
        return EvaluateNode<T>(n.left, p, v) / EvaluateNode<T>(n.right, p, v);
      case Op::kPower:
        // A constant exponent keeps jets finite for negative bases.
        if (nodes_[n.right].constant) {
          const double e = EvaluateNode<double>(n.right, nullptr, v);
          if (e == 2.0) {
            const T b = EvaluateNode<T>(n.left, p, v);
            return b * b;
          }
          return pow(EvaluateNode<T>(n.left, p, v), e);
        }
        return pow(EvaluateNode<T>(n.left, p, v),
                   EvaluateNode<T>(n.right, p, v));
      case Op::kExp:
        return exp(EvaluateNode<T>(n.left, p, v));
      case Op::kLog:
        return log(EvaluateNode<T>(n.left, p, v));
      case Op::kLog10:
        return log(EvaluateNode<T>(n.left, p, v)) / T(std::log(10.0));
      case Op::kSqrt:
        return sqrt(EvaluateNode<T>(n.left, p, v));
      case Op::kSin:
        return sin(EvaluateNode<T>(n.left, p, v));
      case Op::kCos:
        return cos(EvaluateNode<T>(n.left, p, v));
      case Op::kTan:
        return tan(EvaluateNode<T>(n.left, p, v));
      case Op::kAtan:
        return atan(EvaluateNode<T>(n.left, p, v));
    }
    return T(0.0);
  }

  std::vector<Node> nodes_;
  int root_ = -1;
  int num_parameters_ = 0;  // parameter slots named at Parse
};

}  // namespace bundle

#endif  // SOLVERS_NIST_EXPRESSION_H_
