#include "solvers/internal/pcg.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include "solvers/internal/sparse_cholesky.h"

namespace bundle {
namespace internal {
namespace {

// A random SPD block tridiagonal matrix with 6x6 blocks plus a loop block.
BlockSparseSymmetricMatrix RandomSpd(int num_blocks, std::mt19937* rng) {
  std::vector<int> sizes(num_blocks, 6);
  std::vector<std::pair<int, int>> pairs;
  for (int b = 0; b + 1 < num_blocks; ++b) pairs.emplace_back(b, b + 1);
  pairs.emplace_back(0, num_blocks - 1);
  BlockSparseSymmetricMatrix H(sizes, pairs);
  std::normal_distribution<double> normal;
  // H = sum of J^T J over random 3x12 "residuals" on each pair + identity.
  using Rm =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (const auto& [a, b] : pairs) {
    Eigen::MatrixXd J(3, 12);
    for (int i = 0; i < J.size(); ++i) J.data()[i] = normal(*rng);
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const int ia = H.BlockIndex(std::min(a, b), std::max(a, b));
    Eigen::Map<Rm>(H.BlockValues(ia), 6, 6) += JtJ.block(0, 6, 6, 6);
    Eigen::Map<Rm>(H.BlockValues(H.DiagonalBlockIndex(a)), 6, 6) +=
        JtJ.block(0, 0, 6, 6);
    Eigen::Map<Rm>(H.BlockValues(H.DiagonalBlockIndex(b)), 6, 6) +=
        JtJ.block(6, 6, 6, 6);
  }
  for (int b = 0; b < num_blocks; ++b) {
    Eigen::Map<Rm>(H.BlockValues(H.DiagonalBlockIndex(b)), 6, 6) +=
        0.1 * Eigen::MatrixXd::Identity(6, 6);
  }
  return H;
}

TEST(Pcg, MatchesDenseAndCholmod) {
  std::mt19937 rng(1);
  const BlockSparseSymmetricMatrix H = RandomSpd(20, &rng);
  Eigen::VectorXd b(H.num_rows());
  for (int i = 0; i < b.size(); ++i) b[i] = std::normal_distribution<>()(rng);
  const Eigen::VectorXd diagonal = Eigen::VectorXd::Constant(b.size(), 0.01);
  const Eigen::MatrixXd A =
      H.ToDense() + Eigen::MatrixXd(diagonal.asDiagonal());
  const Eigen::VectorXd expected = A.ldlt().solve(b);

  Eigen::VectorXd dense;
  std::string message;
  ASSERT_TRUE(SolveDenseLdlt(H, diagonal, b, &dense, &message)) << message;
  EXPECT_LT((dense - expected).norm(), 1e-9 * expected.norm());

  CholmodSolver cholmod;
  Eigen::VectorXd sparse;
  for (int repeat = 0; repeat < 2; ++repeat) {  // reuses the analysis
    ASSERT_TRUE(cholmod.Solve(H, diagonal, b, &sparse, &message)) << message;
    EXPECT_LT((sparse - expected).norm(), 1e-9 * expected.norm());
  }

  const BlockSparseOperator op(&H, &diagonal, 2);
  const BlockJacobiPreconditioner preconditioner(H, diagonal, 2);
  PcgOptions options;
  options.max_iterations = 500;
  options.relative_tolerance = 1e-12;
  PcgScratch scratch;
  Eigen::VectorXd x;
  const PcgSummary summary =
      SolvePcg(op, &preconditioner, b, options, &scratch, &x);
  EXPECT_TRUE(summary.converged) << summary.message;
  EXPECT_LT((x - expected).norm(), 1e-8 * expected.norm());
  // A tight iteration cap is reported as not converged.
  Eigen::VectorXd y;
  options.max_iterations = 2;
  const PcgSummary capped =
      SolvePcg(op, &preconditioner, b, options, &scratch, &y);
  EXPECT_FALSE(capped.converged);
  EXPECT_EQ(capped.iterations, 2);
}

TEST(Pcg, BlockJacobiHelpsOnBadlyScaledBlocks) {
  std::mt19937 rng(2);
  BlockSparseSymmetricMatrix H = RandomSpd(20, &rng);
  // Scale block b by 10^(b % 4): H_ab *= s_a s_b.
  for (int index = 0; index < H.num_blocks(); ++index) {
    const auto& block = H.block(index);
    const double s =
        std::pow(10.0, block.row % 4) * std::pow(10.0, block.col % 4);
    for (int k = 0; k < 36; ++k) H.BlockValues(index)[k] *= s;
  }
  Eigen::VectorXd b = Eigen::VectorXd::Ones(H.num_rows());
  const Eigen::VectorXd none;
  const BlockSparseOperator op(&H, &none, 1);
  const BlockJacobiPreconditioner preconditioner(H, none, 1);
  PcgOptions options;
  options.max_iterations = 2000;
  options.relative_tolerance = 1e-8;
  PcgScratch scratch;
  Eigen::VectorXd x;
  Eigen::VectorXd y;
  const PcgSummary with =
      SolvePcg(op, &preconditioner, b, options, &scratch, &x);
  const PcgSummary without = SolvePcg(op, nullptr, b, options, &scratch, &y);
  EXPECT_TRUE(with.converged);
  EXPECT_LT(with.iterations, without.iterations / 2)
      << with.iterations << " vs " << without.iterations;
}

TEST(Pcg, IndefiniteMatrixIsReported) {
  BlockSparseSymmetricMatrix H({1, 1}, {});
  H.BlockValues(H.DiagonalBlockIndex(0))[0] = 1.0;
  H.BlockValues(H.DiagonalBlockIndex(1))[0] = -1.0;
  const Eigen::VectorXd none;
  const BlockSparseOperator op(&H, &none, 1);
  PcgScratch scratch;
  Eigen::VectorXd x;
  const PcgSummary summary = SolvePcg(op, nullptr, Eigen::Vector2d(0.0, 1.0),
                                      PcgOptions(), &scratch, &x);
  EXPECT_FALSE(summary.converged);
  EXPECT_NE(summary.message.find("not positive definite"), std::string::npos);
  CholmodSolver cholmod;
  std::string message;
  EXPECT_FALSE(cholmod.Solve(H, none, Eigen::Vector2d(1, 1), &x, &message));
  EXPECT_NE(message.find("not positive definite"), std::string::npos);
}

}  // namespace
}  // namespace internal
}  // namespace bundle
