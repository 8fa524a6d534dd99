#include "solvers/nist/expression.h"

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <functional>

#include <glog/logging.h>

namespace bundle {

// Recursive-descent parser over the grammar in expression.h.
class ExpressionParser {
 public:
  ExpressionParser(const std::string& text,
                   const std::vector<std::string>& parameters,
                   const std::vector<std::string>& variables,
                   const std::map<std::string, double>& constants,
                   Expression* out)
      : text_(text),
        parameters_(parameters),
        variables_(variables),
        constants_(constants),
        out_(out) {}

  Status Run() {
    int root = -1;
    BUNDLE_RETURN_IF_ERROR(ParseExpr(&root));
    SkipSpace();
    if (pos_ != text_.size()) return Error("unexpected '" + Rest() + "'");
    out_->root_ = root;
    return Status::Ok();
  }

 private:
  using Op = Expression::Op;

  Status Error(const std::string& what) const {
    return DataError("expression '" + text_ + "' at column " +
                     std::to_string(pos_ + 1) + ": " + what);
  }
  std::string Rest() const { return text_.substr(pos_, 12); }
  void SkipSpace() {
    while (pos_ < text_.size() &&
           std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      ++pos_;
    }
  }
  bool Accept(const std::string& token) {
    SkipSpace();
    if (text_.compare(pos_, token.size(), token) == 0) {
      pos_ += token.size();
      return true;
    }
    return false;
  }
  int Add(Op op, int left = -1, int right = -1, double value = 0.0,
          int index = 0) {
    Expression::Node node;
    node.op = op;
    node.left = left;
    node.right = right;
    node.value = value;
    node.index = index;
    return out_->AddNode(node);
  }

  Status ParseExpr(int* id) {
    BUNDLE_RETURN_IF_ERROR(ParseTerm(id));
    while (true) {
      SkipSpace();
      Op op;
      if (Accept("+")) {
        op = Op::kAdd;
      } else if (Accept("-")) {
        op = Op::kSubtract;
      } else {
        return Status::Ok();
      }
      int right = -1;
      BUNDLE_RETURN_IF_ERROR(ParseTerm(&right));
      *id = Add(op, *id, right);
    }
  }

  Status ParseTerm(int* id) {
    BUNDLE_RETURN_IF_ERROR(ParseUnary(id));
    while (true) {
      SkipSpace();
      // '*' but not '**'.
      Op op;
      if (text_.compare(pos_, 2, "**") != 0 && Accept("*")) {
        op = Op::kMultiply;
      } else if (Accept("/")) {
        op = Op::kDivide;
      } else {
        return Status::Ok();
      }
      int right = -1;
      BUNDLE_RETURN_IF_ERROR(ParseUnary(&right));
      *id = Add(op, *id, right);
    }
  }

  Status ParseUnary(int* id) {
    if (Accept("-")) {
      int operand = -1;
      BUNDLE_RETURN_IF_ERROR(ParseUnary(&operand));
      *id = Add(Op::kNegate, operand);
      return Status::Ok();
    }
    if (Accept("+")) return ParseUnary(id);
    return ParsePower(id);
  }

  Status ParsePower(int* id) {
    BUNDLE_RETURN_IF_ERROR(ParsePrimary(id));
    if (Accept("**") || Accept("^")) {
      int exponent = -1;
      BUNDLE_RETURN_IF_ERROR(ParseUnary(&exponent));
      *id = Add(Op::kPower, *id, exponent);
    }
    return Status::Ok();
  }

  static char Closing(char open) {
    return open == '(' ? ')' : open == '[' ? ']' : '}';
  }

  Status ParseBracketed(int* id) {
    SkipSpace();
    if (pos_ >= text_.size() ||
        (text_[pos_] != '(' && text_[pos_] != '[' && text_[pos_] != '{')) {
      return Error("expected '(' or '['");
    }
    const char close = Closing(text_[pos_]);
    ++pos_;
    BUNDLE_RETURN_IF_ERROR(ParseExpr(id));
    SkipSpace();
    if (pos_ >= text_.size() || text_[pos_] != close) {
      return Error(std::string("expected '") + close + "'");
    }
    ++pos_;
    return Status::Ok();
  }

  Status ParsePrimary(int* id) {
    SkipSpace();
    if (pos_ >= text_.size()) return Error("unexpected end");
    const char c = text_[pos_];
    if (c == '(' || c == '[' || c == '{') return ParseBracketed(id);
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      const char* begin = text_.c_str() + pos_;
      char* end = nullptr;
      const double value = std::strtod(begin, &end);
      if (end == begin) return Error("bad number");
      pos_ += end - begin;
      *id = Add(Op::kNumber, -1, -1, value);
      return Status::Ok();
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const size_t start = pos_;
      while (pos_ < text_.size() &&
             (std::isalnum(static_cast<unsigned char>(text_[pos_])) ||
              text_[pos_] == '_')) {
        ++pos_;
      }
      const std::string name = text_.substr(start, pos_ - start);
      static const std::pair<const char*, Op> kFunctions[] = {
          {"exp", Op::kExp},     {"log", Op::kLog},   {"ln", Op::kLog},
          {"log10", Op::kLog10}, {"sqrt", Op::kSqrt}, {"sin", Op::kSin},
          {"cos", Op::kCos},     {"tan", Op::kTan},   {"atan", Op::kAtan},
          {"arctan", Op::kAtan}};
      for (const auto& [function, op] : kFunctions) {
        if (name == function) {
          int argument = -1;
          BUNDLE_RETURN_IF_ERROR(ParseBracketed(&argument));
          *id = Add(op, argument);
          return Status::Ok();
        }
      }
      for (size_t i = 0; i < parameters_.size(); ++i) {
        if (parameters_[i] == name) {
          *id = Add(Op::kParameter, -1, -1, 0.0, static_cast<int>(i));
          return Status::Ok();
        }
      }
      for (size_t i = 0; i < variables_.size(); ++i) {
        if (variables_[i] == name) {
          *id = Add(Op::kVariable, -1, -1, 0.0, static_cast<int>(i));
          return Status::Ok();
        }
      }
      const auto it = constants_.find(name);
      if (it != constants_.end()) {
        *id = Add(Op::kNumber, -1, -1, it->second);
        return Status::Ok();
      }
      if (name == "pi") {
        *id = Add(Op::kNumber, -1, -1, M_PI);
        return Status::Ok();
      }
      pos_ = start;
      return Error("unknown name '" + name + "'");
    }
    return Error(std::string("unexpected '") + c + "'");
  }

  const std::string& text_;
  const std::vector<std::string>& parameters_;
  const std::vector<std::string>& variables_;
  const std::map<std::string, double>& constants_;
  Expression* out_;
  size_t pos_ = 0;
};

int Expression::AddNode(Node node) {
  node.constant = node.op != Op::kParameter;
  if (node.left >= 0)
    node.constant = node.constant && nodes_[node.left].constant;
  if (node.right >= 0) {
    node.constant = node.constant && nodes_[node.right].constant;
  }
  nodes_.push_back(node);
  return static_cast<int>(nodes_.size()) - 1;
}

// Builds d/d(parameter) into a copy of the expression's nodes (the original
// nodes stay valid as sub-expressions of the derivative).
class ExpressionDifferentiator {
 public:
  using Op = Expression::Op;

  ExpressionDifferentiator(const Expression& f, int parameter)
      : out_(f), parameter_(parameter), memo_(f.nodes_.size(), -1) {}

  Expression Run() {
    out_.root_ = Derive(out_.root_);
    return std::move(out_);
  }

 private:
  const Expression::Node& node(int id) const { return out_.nodes_[id]; }
  bool IsNumber(int id, double value) const {
    return node(id).op == Op::kNumber && node(id).value == value;
  }
  bool IsNumber(int id) const { return node(id).op == Op::kNumber; }

  int Number(double value) {
    Expression::Node n;
    n.op = Op::kNumber;
    n.value = value;
    return out_.AddNode(n);
  }
  int Unary(Op op, int a) {
    if (op == Op::kNegate && node(a).op == Op::kNegate) return node(a).left;
    Expression::Node n;
    n.op = op;
    n.left = a;
    const int id = out_.AddNode(n);
    return IsNumber(a) ? Fold(id) : id;
  }
  int Binary(Op op, int a, int b) {
    switch (op) {
      case Op::kAdd:
        if (IsNumber(a, 0.0)) return b;
        if (IsNumber(b, 0.0)) return a;
        if (node(b).op == Op::kNegate) {
          return Binary(Op::kSubtract, a, node(b).left);
        }
        break;
      case Op::kSubtract:
        if (IsNumber(b, 0.0)) return a;
        if (IsNumber(a, 0.0)) return Unary(Op::kNegate, b);
        if (node(b).op == Op::kNegate) return Binary(Op::kAdd, a, node(b).left);
        break;
      case Op::kMultiply:
        if (IsNumber(a, 0.0) || IsNumber(b, 0.0)) return Number(0.0);
        if (IsNumber(a, 1.0)) return b;
        if (IsNumber(b, 1.0)) return a;
        if (IsNumber(a, -1.0)) return Unary(Op::kNegate, b);
        if (IsNumber(b, -1.0)) return Unary(Op::kNegate, a);
        break;
      case Op::kDivide:
        if (IsNumber(a, 0.0)) return Number(0.0);
        if (IsNumber(b, 1.0)) return a;
        break;
      case Op::kPower:
        if (IsNumber(b, 1.0)) return a;
        if (IsNumber(b, 0.0)) return Number(1.0);
        break;
      default:
        break;
    }
    Expression::Node n;
    n.op = op;
    n.left = a;
    n.right = b;
    const int id = out_.AddNode(n);
    return IsNumber(a) && IsNumber(b) ? Fold(id) : id;
  }
  // Replaces a node over numbers by its value.
  int Fold(int id) {
    const double value = out_.EvaluateNode<double>(id, nullptr, nullptr);
    out_.nodes_.pop_back();
    return Number(value);
  }

  int Derive(int id) {
    if (id < static_cast<int>(memo_.size()) && memo_[id] >= 0) {
      return memo_[id];
    }
    const Expression::Node n = node(id);
    int d = -1;
    if (n.constant) {
      d = Number(0.0);
    } else {
      switch (n.op) {
        case Op::kNumber:
        case Op::kVariable:
          d = Number(0.0);
          break;
        case Op::kParameter:
          d = Number(n.index == parameter_ ? 1.0 : 0.0);
          break;
        case Op::kNegate:
          d = Unary(Op::kNegate, Derive(n.left));
          break;
        case Op::kAdd:
        case Op::kSubtract:
          d = Binary(n.op, Derive(n.left), Derive(n.right));
          break;
        case Op::kMultiply:
          d = Binary(Op::kAdd, Binary(Op::kMultiply, Derive(n.left), n.right),
                     Binary(Op::kMultiply, n.left, Derive(n.right)));
          break;
        case Op::kDivide: {
          // (u/v)' = u'/v - u v' / v^2
          const int u_prime = Binary(Op::kDivide, Derive(n.left), n.right);
          const int v_prime = Derive(n.right);
          d = Binary(Op::kSubtract, u_prime,
                     Binary(Op::kDivide, Binary(Op::kMultiply, n.left, v_prime),
                            Binary(Op::kMultiply, n.right, n.right)));
          break;
        }
        case Op::kPower:
          if (node(n.right).constant) {
            // e u^(e-1) u'
            const int e_minus_one = Binary(Op::kSubtract, n.right, Number(1.0));
            d = Binary(Op::kMultiply,
                       Binary(Op::kMultiply, n.right,
                              Binary(Op::kPower, n.left, e_minus_one)),
                       Derive(n.left));
          } else {
            // u^v (v' log u + v u' / u)
            const int log_u = Unary(Op::kLog, n.left);
            const int inner = Binary(
                Op::kAdd, Binary(Op::kMultiply, Derive(n.right), log_u),
                Binary(Op::kDivide,
                       Binary(Op::kMultiply, n.right, Derive(n.left)), n.left));
            d = Binary(Op::kMultiply, id, inner);
          }
          break;
        case Op::kExp:
          d = Binary(Op::kMultiply, id, Derive(n.left));
          break;
        case Op::kLog:
          d = Binary(Op::kDivide, Derive(n.left), n.left);
          break;
        case Op::kLog10:
          d = Binary(Op::kDivide, Derive(n.left),
                     Binary(Op::kMultiply, n.left, Number(std::log(10.0))));
          break;
        case Op::kSqrt:
          d = Binary(Op::kDivide, Derive(n.left),
                     Binary(Op::kMultiply, Number(2.0), id));
          break;
        case Op::kSin:
          d = Binary(Op::kMultiply, Unary(Op::kCos, n.left), Derive(n.left));
          break;
        case Op::kCos:
          d = Unary(Op::kNegate, Binary(Op::kMultiply, Unary(Op::kSin, n.left),
                                        Derive(n.left)));
          break;
        case Op::kTan: {
          const int c = Unary(Op::kCos, n.left);
          d = Binary(Op::kDivide, Derive(n.left), Binary(Op::kMultiply, c, c));
          break;
        }
        case Op::kAtan:
          d = Binary(Op::kDivide, Derive(n.left),
                     Binary(Op::kAdd, Number(1.0),
                            Binary(Op::kMultiply, n.left, n.left)));
          break;
      }
    }
    if (id < static_cast<int>(memo_.size())) memo_[id] = d;
    return d;
  }

  Expression out_;
  int parameter_;
  std::vector<int> memo_;  // original node -> its derivative node
};

Expression Expression::Derivative(int parameter) const {
  CHECK(parameter >= 0 && parameter < num_parameters_)
      << "parameter " << parameter << " of " << num_parameters_;
  Expression d = ExpressionDifferentiator(*this, parameter).Run();
  // Keep only the nodes the derivative reaches (the copy of the original
  // tree is mostly garbage after differentiation).
  Expression compact;
  compact.num_parameters_ = num_parameters_;
  std::vector<int> remap(d.nodes_.size(), -1);
  std::vector<char> seen(d.nodes_.size(), 0);
  // Post-order so children come first.
  std::vector<std::pair<int, bool>> work = {{d.root_, false}};
  while (!work.empty()) {
    auto [id, expanded] = work.back();
    work.pop_back();
    if (expanded) {
      if (remap[id] >= 0) continue;
      Node n = d.nodes_[id];
      if (n.left >= 0) n.left = remap[n.left];
      if (n.right >= 0) n.right = remap[n.right];
      remap[id] = compact.AddNode(n);
      continue;
    }
    if (seen[id]) continue;
    seen[id] = 1;
    work.push_back({id, true});
    if (d.nodes_[id].right >= 0) work.push_back({d.nodes_[id].right, false});
    if (d.nodes_[id].left >= 0) work.push_back({d.nodes_[id].left, false});
  }
  compact.root_ = remap[d.root_];
  return compact;
}

int Expression::NumNodes() const {
  std::vector<char> seen(nodes_.size(), 0);
  std::vector<int> stack = {root_};
  int count = 0;
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    if (id < 0 || seen[id]) continue;
    seen[id] = 1;
    ++count;
    stack.push_back(nodes_[id].left);
    stack.push_back(nodes_[id].right);
  }
  return count;
}

std::string Expression::ToString(
    const std::vector<std::string>& parameters,
    const std::vector<std::string>& variables) const {
  std::function<std::string(int)> text = [&](int id) -> std::string {
    const Node& n = nodes_[id];
    auto binary = [&](const char* op) {
      return "(" + text(n.left) + " " + op + " " + text(n.right) + ")";
    };
    auto call = [&](const char* f) {
      return std::string(f) + "(" + text(n.left) + ")";
    };
    switch (n.op) {
      case Op::kNumber: {
        char buffer[32];
        std::snprintf(buffer, sizeof(buffer), "%.17g", n.value);
        return buffer;
      }
      case Op::kParameter:
        return n.index < static_cast<int>(parameters.size())
                   ? parameters[n.index]
                   : "p" + std::to_string(n.index);
      case Op::kVariable:
        return n.index < static_cast<int>(variables.size())
                   ? variables[n.index]
                   : "v" + std::to_string(n.index);
      case Op::kNegate:
        return "(-" + text(n.left) + ")";
      case Op::kAdd:
        return binary("+");
      case Op::kSubtract:
        return binary("-");
      case Op::kMultiply:
        return binary("*");
      case Op::kDivide:
        return binary("/");
      case Op::kPower:
        return binary("**");
      case Op::kExp:
        return call("exp");
      case Op::kLog:
        return call("log");
      case Op::kLog10:
        return call("log10");
      case Op::kSqrt:
        return call("sqrt");
      case Op::kSin:
        return call("sin");
      case Op::kCos:
        return call("cos");
      case Op::kTan:
        return call("tan");
      case Op::kAtan:
        return call("atan");
    }
    return "?";
  };
  return text(root_);
}

StatusOr<Expression> Expression::Parse(
    const std::string& text, const std::vector<std::string>& parameters,
    const std::vector<std::string>& variables,
    const std::map<std::string, double>& constants) {
  Expression expression;
  expression.num_parameters_ = static_cast<int>(parameters.size());
  ExpressionParser parser(text, parameters, variables, constants, &expression);
  BUNDLE_RETURN_IF_ERROR(parser.Run());
  return expression;
}

}  // namespace bundle
