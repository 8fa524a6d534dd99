// BlockSparseSymmetricMatrix: the stored blocks of a pattern (upper
// triangle, duplicates and either order merged), the dense form, and the
// product against the dense one, deterministic across thread counts.
#include "solvers/block_sparse_matrix.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace bundle {
namespace {

// Blocks of sizes 2, 3, 1 with (0,1) twice (once as (1,0)) and (2,0).
BlockSparseSymmetricMatrix SmallMatrix() {
  return BlockSparseSymmetricMatrix({2, 3, 1}, {{0, 1}, {1, 0}, {2, 0}});
}

// Random values; the diagonal blocks symmetric (as normal equations are).
void FillRandom(BlockSparseSymmetricMatrix* m) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double& v : m->values()) v = u(rng);
  for (int r = 0; r < m->num_block_rows(); ++r) {
    const int n = m->block_size(r);
    double* v = m->BlockValues(m->DiagonalBlockIndex(r));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < i; ++j) v[i * n + j] = v[j * n + i];
    }
  }
}

TEST(BlockSparseSymmetricMatrix, StoresTheUpperTrianglePattern) {
  const BlockSparseSymmetricMatrix m = SmallMatrix();
  EXPECT_EQ(m.num_block_rows(), 3);
  EXPECT_EQ(m.num_rows(), 6);
  EXPECT_EQ(m.block_offset(2), 5);
  // Three diagonal blocks, (0,1) once, (0,2).
  EXPECT_EQ(m.num_blocks(), 5);
  EXPECT_EQ(m.BlockIndex(0, 1), m.BlockIndex(1, 0));
  EXPECT_GE(m.BlockIndex(0, 2), 0);
  EXPECT_EQ(m.BlockIndex(1, 2), -1);
  for (int r = 0; r < 3; ++r) {
    const auto& block = m.block(m.DiagonalBlockIndex(r));
    EXPECT_EQ(block.row, r);
    EXPECT_EQ(block.col, r);
  }
  for (int b = 0; b < m.num_blocks(); ++b)
    EXPECT_LE(m.block(b).row, m.block(b).col);
  // 2x2 + 3x3 + 1x1 + 2x3 + 2x1 values.
  EXPECT_EQ(m.values().size(), 4u + 9u + 1u + 6u + 2u);
}

TEST(BlockSparseSymmetricMatrix, DenseFormIsSymmetricWithTheBlocks) {
  BlockSparseSymmetricMatrix m = SmallMatrix();
  FillRandom(&m);
  const Eigen::MatrixXd dense = m.ToDense();
  ASSERT_EQ(dense.rows(), 6);
  // Off the diagonal blocks, the dense form mirrors the upper triangle.
  const int b01 = m.BlockIndex(0, 1);
  const double* v = m.BlockValues(b01);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(dense(i, 2 + j), v[i * 3 + j]);
      EXPECT_EQ(dense(2 + j, i), v[i * 3 + j]);
    }
  }
  // (1,2) is not stored: zero.
  EXPECT_EQ(dense.block(2, 5, 3, 1).norm(), 0.0);
  m.SetZero();
  EXPECT_EQ(m.ToDense().norm(), 0.0);
}

TEST(BlockSparseSymmetricMatrix, MultiplyIsTheDenseProductOnAnyThreads) {
  BlockSparseSymmetricMatrix m = SmallMatrix();
  FillRandom(&m);
  EXPECT_EQ((m.ToDense() - m.ToDense().transpose()).norm(), 0.0);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(6, -1.0, 2.0);
  const Eigen::VectorXd diagonal = Eigen::VectorXd::Constant(6, 0.25);
  Eigen::VectorXd y1(6), y2(6), plain(6);
  m.Multiply(x.data(), y1.data(), diagonal.data(), 1);
  m.Multiply(x.data(), y2.data(), diagonal.data(), 2);
  m.Multiply(x.data(), plain.data(), nullptr, 2);
  const Eigen::VectorXd expected =
      (m.ToDense() + Eigen::MatrixXd(diagonal.asDiagonal())) * x;
  EXPECT_LT((y1 - expected).norm(), 1e-12);
  EXPECT_LT((plain - m.ToDense() * x).norm(), 1e-12);
  // Deterministic: the same bits whatever the thread count.
  for (int i = 0; i < 6; ++i) EXPECT_EQ(y1[i], y2[i]);
}

}  // namespace
}  // namespace bundle
