#include "solvers/nlls_problem.h"

#include <glog/logging.h>

namespace bundle {

int NllsProblem::AddParameterBlock(double* values, int size,
                                   std::shared_ptr<const Manifold> manifold) {
  CHECK(values != nullptr);
  CHECK_GT(size, 0);
  ParameterBlock block;
  block.values = values;
  block.size = size;
  block.tangent_size = size;
  if (manifold != nullptr) {
    CHECK_EQ(manifold->AmbientSize(), size);
    block.tangent_size = manifold->TangentSize();
  }
  block.manifold = std::move(manifold);
  parameter_blocks_.push_back(std::move(block));
  return static_cast<int>(parameter_blocks_.size()) - 1;
}

void NllsProblem::SetParameterBlockConstant(int block, bool constant) {
  CHECK_GE(block, 0);
  CHECK_LT(block, NumParameterBlocks());
  parameter_blocks_[block].constant = constant;
}

int NllsProblem::AddResidualBlock(std::unique_ptr<ResidualTerm> term,
                                  std::vector<int> blocks, double weight,
                                  const RobustLoss& loss,
                                  LossScope loss_scope) {
  CHECK(term != nullptr);
  CHECK_GE(weight, 0.0);
  for (int b : blocks) {
    CHECK_GE(b, 0);
    CHECK_LT(b, NumParameterBlocks());
  }
  ResidualBlock residual;
  num_residuals_ += term->NumResiduals();
  residual.term = std::move(term);
  residual.blocks = std::move(blocks);
  residual.weight = weight;
  residual.loss = loss;
  residual.loss_scope = loss_scope;
  residual_blocks_.push_back(std::move(residual));
  return static_cast<int>(residual_blocks_.size()) - 1;
}

}  // namespace bundle
