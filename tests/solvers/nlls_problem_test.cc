#include "solvers/nlls_problem.h"

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "solvers/block_sparse_matrix.h"
#include "solvers/nlls_evaluator.h"

namespace bundle {
namespace {

// r = (x - 3, x + 1) as one block: the loss on the whole block vs per row.
class TwoRows final : public ResidualTerm {
 public:
  int NumResiduals() const override { return 2; }
  bool Evaluate(const double* const* parameters, double* residuals,
                double* const* jacobians) const override {
    residuals[0] = parameters[0][0] - 3.0;
    residuals[1] = parameters[0][0] + 1.0;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      jacobians[0][0] = 1.0;
      jacobians[0][1] = 1.0;
    }
    return true;
  }
};

TEST(NllsProblem, PerResidualLossAppliesToEachRow) {
  const RobustLoss huber{LossType::kHuber, 1.0};
  for (LossScope scope : {LossScope::kBlock, LossScope::kPerResidual}) {
    double x = 0.0;
    NllsProblem problem;
    problem.AddParameterBlock(&x, 1);
    problem.AddResidualBlock(std::make_unique<TwoRows>(), {0}, 2.0, huber,
                             scope);
    const NllsEvaluator evaluator(&problem, 1);
    double cost = 0.0;
    Eigen::VectorXd gradient;
    BlockSparseSymmetricMatrix H = evaluator.CreateHessian();
    ASSERT_TRUE(evaluator.Linearize(&cost, &gradient, &H, false, nullptr));
    if (scope == LossScope::kBlock) {
      // s = 9 + 1: rho = 2 sqrt(10) - 1, rho' = 1 / sqrt(10).
      EXPECT_DOUBLE_EQ(cost, 2.0 * std::sqrt(10.0) - 1.0);
      EXPECT_DOUBLE_EQ(gradient[0], 2.0 / std::sqrt(10.0) * (-3.0 + 1.0));
      EXPECT_DOUBLE_EQ(H.ToDense()(0, 0), 2.0 / std::sqrt(10.0) * 2.0);
    } else {
      // rho(9) = 5, rho'(9) = 1/3; rho(1) = 1, rho'(1) = 1.
      EXPECT_DOUBLE_EQ(cost, 5.0 + 1.0);
      EXPECT_NEAR(gradient[0], 2.0 * (-3.0 / 3.0 + 1.0), 1e-15);
      EXPECT_DOUBLE_EQ(H.ToDense()(0, 0), 2.0 * (1.0 / 3.0 + 1.0));
    }
  }
}

}  // namespace
}  // namespace bundle
