#include "solvers/nist/expression.h"

#include <cmath>
#include <string>

#include <ceres/jet.h>
#include <gtest/gtest.h>

namespace bundle {
namespace {

TEST(Expression, ParsesNistSyntaxAndEvaluatesOnJets) {
  auto e = Expression::Parse("b1 * (b2+x)**(-1/b3) - exp[-x*b2]/pi + e",
                             {"b1", "b2", "b3"}, {"x"}, {{"e", 0.0}});
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  const double b[3] = {2.0, 0.5, 4.0};
  const double x = 1.5;
  const double expected = 2.0 * std::pow(2.0, -0.25) - std::exp(-0.75) / M_PI;
  EXPECT_NEAR(e->Evaluate<double>(b, &x), expected, 1e-14);
  using Jet = ceres::Jet<double, 3>;
  const Jet bj[3] = {Jet(2.0, 0), Jet(0.5, 1), Jet(4.0, 2)};
  const Jet value = e->Evaluate<Jet>(bj, &x);
  EXPECT_NEAR(value.a, expected, 1e-14);
  EXPECT_NEAR(value.v[0], std::pow(2.0, -0.25), 1e-12);  // d/db1
  // -x**2 is -(x**2); a negative base with a constant exponent stays finite.
  auto square = Expression::Parse("-x**2 + b1*x**3", {"b1"}, {"x"});
  ASSERT_TRUE(square.ok());
  const double minus_two = -2.0;
  const Jet one[1] = {Jet(1.0, 0)};
  const auto jet = square->Evaluate<Jet>(one, &minus_two);
  EXPECT_DOUBLE_EQ(jet.a, -4.0 - 8.0);
  EXPECT_DOUBLE_EQ(jet.v[0], -8.0);
}

TEST(Expression, SymbolicDerivativeFoldsConstants) {
  auto e = Expression::Parse("b1*exp[-b2*x] + 3*b2**2 + 2*3 + x/b1",
                             {"b1", "b2"}, {"x"});
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  const Expression d1 = e->Derivative(0);
  const Expression d2 = e->Derivative(1);
  // d/db1 = exp(-b2 x) - x / b1^2; the constant 2*3 and 3*b2**2 vanish.
  EXPECT_EQ(d1.ToString({"b1", "b2"}, {"x"}),
            "(exp(((-b2) * x)) - (x / (b1 * b1)))");
  const double b[2] = {1.7, 0.3};
  const double x = 2.5;
  EXPECT_NEAR(d1.Evaluate<double>(b, &x),
              std::exp(-0.3 * 2.5) - 2.5 / (1.7 * 1.7), 1e-14);
  EXPECT_NEAR(d2.Evaluate<double>(b, &x),
              -1.7 * 2.5 * std::exp(-0.3 * 2.5) + 6.0 * 0.3, 1e-14);
  // A derivative of a parameter-free expression is the number 0.
  auto constant = Expression::Parse("2*x + 3", {"b1"}, {"x"});
  ASSERT_TRUE(constant.ok());
  EXPECT_EQ(constant->Derivative(0).ToString(), "0");
  EXPECT_EQ(constant->Derivative(0).NumNodes(), 1);
  // Numbers fold: d/db1 (b1 * (2 + 3)) = 5.
  auto product = Expression::Parse("b1*(2+3)", {"b1"}, {});
  ASSERT_TRUE(product.ok());
  EXPECT_EQ(product->Derivative(0).ToString(), "(2 + 3)")
      << "the parsed tree is not folded, only what the derivative builds";
  EXPECT_EQ(product->Derivative(0).Derivative(0).ToString(), "0");
}

TEST(Expression, ErrorsNameTheProblem) {
  auto unknown = Expression::Parse("b1*z", {"b1"}, {"x"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("unknown name 'z'"),
            std::string::npos);
  auto unbalanced = Expression::Parse("exp[-b1*x", {"b1"}, {"x"});
  ASSERT_FALSE(unbalanced.ok());
  EXPECT_NE(unbalanced.status().message().find("expected ']'"),
            std::string::npos)
      << unbalanced.status().message();
}

}  // namespace
}  // namespace bundle
