// RobustLoss: rho and its derivatives as the header defines them (Ceres'
// scaling), against finite differences, the Ceres twin, the names and the
// scale check.
#include "solvers/robust_loss.h"

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <gtest/gtest.h>

namespace bundle {
namespace {

constexpr LossType kAllTypes[] = {LossType::kL2, LossType::kHuber,
                                  LossType::kCauchy, LossType::kTukey};

// rho(s) as the header writes it, with a = scale.
double Rho(LossType type, double a, double s) {
  const double a2 = a * a;
  switch (type) {
    case LossType::kL2:
      return s;
    case LossType::kHuber:
      return s <= a2 ? s : 2.0 * a * std::sqrt(s) - a2;
    case LossType::kCauchy:
      return a2 * std::log1p(s / a2);
    case LossType::kTukey:
      return s <= a2 ? a2 / 3.0 * (1.0 - std::pow(1.0 - s / a2, 3)) : a2 / 3.0;
  }
  return 0.0;
}

TEST(RobustLoss, RhoIsTheHeadersFormula) {
  for (const LossType type : kAllTypes) {
    const RobustLoss loss{type, 0.5};
    for (const double s : {0.0, 0.01, 0.2, 0.25, 0.3, 1.0, 7.0}) {
      double rho[3];
      loss.Evaluate(s, rho);
      EXPECT_NEAR(rho[0], Rho(type, 0.5, s), 1e-12)
          << LossTypeName(type) << " s = " << s;
    }
  }
}

TEST(RobustLoss, DerivativesMatchFiniteDifferences) {
  const double h = 1e-6;
  for (const LossType type : kAllTypes) {
    const RobustLoss loss{type, 0.5};
    // Away from the kinks at s = a^2 (Huber's second, Tukey's first
    // derivative are not smooth there).
    for (const double s : {0.01, 0.1, 0.4, 1.0, 5.0}) {
      double rho[3], plus[3], minus[3];
      loss.Evaluate(s, rho);
      loss.Evaluate(s + h, plus);
      loss.Evaluate(s - h, minus);
      EXPECT_NEAR(rho[1], (plus[0] - minus[0]) / (2 * h), 1e-6)
          << LossTypeName(type) << " s = " << s;
      EXPECT_NEAR(rho[2], (plus[1] - minus[1]) / (2 * h), 1e-5)
          << LossTypeName(type) << " s = " << s;
    }
  }
}

TEST(RobustLoss, EveryLossIsQuadraticNearZero) {
  for (const LossType type : kAllTypes) {
    double rho[3];
    RobustLoss{type, 0.5}.Evaluate(0.0, rho);
    EXPECT_EQ(rho[0], 0.0) << LossTypeName(type);
    EXPECT_NEAR(rho[1], 1.0, 1e-12) << LossTypeName(type);
  }
}

TEST(RobustLoss, CeresTwinHasTheSameRho) {
  EXPECT_EQ((RobustLoss{LossType::kL2, 1.0}.CreateCeresLoss()), nullptr);
  for (const LossType type :
       {LossType::kHuber, LossType::kCauchy, LossType::kTukey}) {
    const RobustLoss loss{type, 0.3};
    const std::unique_ptr<ceres::LossFunction> ceres(loss.CreateCeresLoss());
    ASSERT_NE(ceres, nullptr) << LossTypeName(type);
    for (const double s : {0.01, 0.05, 0.2, 2.0}) {
      double ours[3], theirs[3];
      loss.Evaluate(s, ours);
      ceres->Evaluate(s, theirs);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(ours[k], theirs[k], 1e-12)
            << LossTypeName(type) << " s = " << s << " rho[" << k << "]";
      }
    }
  }
}

TEST(RobustLoss, NamesRoundTrip) {
  for (const LossType type : kAllTypes) {
    LossType parsed = LossType::kL2;
    ASSERT_TRUE(ParseLossType(LossTypeName(type), &parsed));
    EXPECT_EQ(parsed, type);
  }
  LossType parsed = LossType::kHuber;
  EXPECT_FALSE(ParseLossType("squared", &parsed));
  EXPECT_EQ(parsed, LossType::kHuber);
}

TEST(RobustLoss, ValidateNamesTheRelativeKey) {
  std::string error;
  EXPECT_TRUE((RobustLoss{LossType::kHuber, 0.1}.Validate(&error)));
  EXPECT_FALSE((RobustLoss{LossType::kHuber, 0.0}.Validate(&error)));
  EXPECT_EQ(error, "scale = 0; must be a finite number > 0");
  EXPECT_FALSE(
      (RobustLoss{LossType::kCauchy, std::numeric_limits<double>::infinity()}
           .Validate(&error)));
  EXPECT_EQ(error.rfind("scale = inf", 0), 0u) << error;
  EXPECT_FALSE((RobustLoss{LossType::kL2, -1.0}.Validate(nullptr)));
}

}  // namespace
}  // namespace bundle
