#include "solvers/nlls_evaluator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glog/logging.h>

#include "libbundle/util/parallel_for.h"
#include "solvers/internal/parallel.h"

namespace bundle {
namespace {

using MatrixRM =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Chunks of residual blocks: at most about this many, each of at least
// kMinChunkResiduals residual rows (a residual block is never split).
constexpr int64_t kMaxChunks = 32;
constexpr int64_t kMinChunkResiduals = 512;
// H blocks below which the chunk sum runs on the calling thread.
constexpr int64_t kMinParallelHessianBlocks = 256;
// Entries per block when summing chunk gradients.
constexpr int64_t kSumBlock = 4096;

}  // namespace

NllsEvaluator::NllsEvaluator(const NllsProblem* problem, int num_threads,
                             std::optional<RobustLoss> loss_override)
    : problem_(problem),
      num_threads_(ResolveNumThreads(num_threads)),
      loss_override_(loss_override) {
  const int num_blocks = problem->NumParameterBlocks();
  variable_.assign(num_blocks, -1);
  std::vector<int> sizes;
  for (int b = 0; b < num_blocks; ++b) {
    const auto& block = problem->parameter_block(b);
    if (block.constant) continue;
    variable_[b] = static_cast<int>(variable_block_.size());
    variable_block_.push_back(b);
    tangent_offset_.push_back(num_effective_parameters_);
    state_offset_.push_back(state_size_);
    num_effective_parameters_ += block.tangent_size;
    state_size_ += block.size;
    sizes.push_back(block.tangent_size);
  }
  const int num_terms = problem->NumResidualBlocks();
  std::vector<std::pair<int, int>> pairs;
  layout_.resize(num_terms);
  pair_offset_.resize(num_terms + 1, 0);
  block_terms_.assign(variable_block_.size(), {});
  for (int k = 0; k < num_terms; ++k) {
    const auto& term = problem->residual_block(k);
    const int m = term.term->NumResiduals();
    layout_[k].jacobian_offset = jacobian_size_;
    layout_[k].residual_offset = num_residuals_;
    int64_t jacobian = 0;
    std::vector<int> vars;
    for (int b : term.blocks) {
      const int tangent = problem->parameter_block(b).tangent_size;
      if (variable_[b] >= 0) {
        vars.push_back(variable_[b]);
        block_terms_[variable_[b]].push_back({k, jacobian_size_ + jacobian});
        jacobian += static_cast<int64_t>(m) * tangent;
      }
    }
    std::vector<int> sorted = vars;
    std::sort(sorted.begin(), sorted.end());
    CHECK(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end())
        << "residual block " << k << " uses a parameter block twice";
    for (size_t a = 0; a < vars.size(); ++a) {
      for (size_t b = a; b < vars.size(); ++b)
        pairs.emplace_back(vars[a], vars[b]);
    }
    int64_t all_jacobian = 0;
    for (int b : term.blocks) {
      all_jacobian +=
          static_cast<int64_t>(m) * problem->parameter_block(b).tangent_size;
    }
    max_jacobian_per_term_ = std::max(max_jacobian_per_term_, all_jacobian);
    max_residuals_per_term_ = std::max(max_residuals_per_term_, m);
    max_blocks_per_term_ =
        std::max(max_blocks_per_term_, static_cast<int>(term.blocks.size()));
    jacobian_size_ += jacobian;
    num_residuals_ += m;
    pair_offset_[k + 1] =
        pair_offset_[k] + static_cast<int64_t>(vars.size() * vars.size());
  }
  structure_ = BlockSparseSymmetricMatrix(sizes, pairs);
  pairs = {};

  // Chunks of consecutive terms with about equal residual counts.
  const int64_t target = std::max<int64_t>(
      kMinChunkResiduals, (num_residuals_ + kMaxChunks - 1) / kMaxChunks);
  chunk_begin_.push_back(0);
  int64_t in_chunk = 0;
  for (int k = 0; k < num_terms; ++k) {
    in_chunk += std::max(1, problem->residual_block(k).term->NumResiduals());
    if (in_chunk >= target || k + 1 == num_terms) {
      chunk_begin_.push_back(k + 1);
      in_chunk = 0;
    }
  }

  // Each chunk's H buffer holds the blocks its terms touch, in first-touch
  // order; sources_ lists, per H block, the chunks holding it in chunk order.
  const int64_t num_chunks = NumChunks();
  const int num_h_blocks = structure_.num_blocks();
  auto block_values = [&](int index) {
    const auto& block = structure_.block(index);
    return static_cast<int64_t>(structure_.block_size(block.row)) *
           structure_.block_size(block.col);
  };
  pair_hessian_offset_.resize(pair_offset_[num_terms]);
  chunk_hessian_size_.assign(num_chunks, 0);
  std::vector<int64_t> local(num_h_blocks, -1);
  std::vector<int> touched;
  std::vector<std::vector<std::pair<int, int64_t>>> per_chunk(num_chunks);
  std::vector<int64_t> count(num_h_blocks + 1, 0);
  for (int64_t c = 0; c < num_chunks; ++c) {
    int64_t size = 0;
    for (int64_t k = chunk_begin_[c]; k < chunk_begin_[c + 1]; ++k) {
      std::vector<int> vars;
      for (int b : problem->residual_block(static_cast<int>(k)).blocks) {
        if (variable_[b] >= 0) vars.push_back(variable_[b]);
      }
      const int n = static_cast<int>(vars.size());
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) {
          const int index = structure_.BlockIndex(vars[a], vars[b]);
          if (local[index] < 0) {
            local[index] = size;
            size += block_values(index);
            touched.push_back(index);
          }
          pair_hessian_offset_[pair_offset_[k] + a * n + b] = local[index];
        }
      }
    }
    chunk_hessian_size_[c] = size;
    for (int index : touched) {
      per_chunk[c].emplace_back(index, local[index]);
      ++count[index + 1];
      local[index] = -1;
    }
    touched.clear();
  }
  source_begin_.assign(num_h_blocks + 1, 0);
  for (int b = 0; b < num_h_blocks; ++b) {
    source_begin_[b + 1] = source_begin_[b] + count[b + 1];
  }
  sources_.resize(source_begin_[num_h_blocks]);
  std::vector<int64_t> fill(source_begin_.begin(), source_begin_.end() - 1);
  for (int64_t c = 0; c < num_chunks; ++c) {
    for (const auto& [index, offset] : per_chunk[c]) {
      sources_[fill[index]++] = {static_cast<int>(c), offset};
    }
  }
}

int NllsEvaluator::ChunkThreads() const {
  return internal::ThreadsFor(NumChunks(), 2, num_threads_);
}

int NllsEvaluator::BlockThreads() const {
  return internal::ThreadsFor(NumVariableBlocks(), internal::kMinParallelBlocks,
                              num_threads_);
}

BlockSparseSymmetricMatrix NllsEvaluator::CreateHessian() const {
  return structure_;
}

const RobustLoss& NllsEvaluator::LossOf(int term) const {
  return loss_override_ ? *loss_override_ : problem_->residual_block(term).loss;
}

template <int M>
bool NllsEvaluator::AccumulateFixed(int64_t k, int num_vars, const int* vars,
                                    double* const* var_jacobians,
                                    const double* residuals, double w,
                                    double* gradient, double* hessian,
                                    bool diagonal_only) const {
  for (int a = 0; a < num_vars; ++a) {
    if (structure_.block_size(vars[a]) != 6) return false;
  }
  using Jacobian = Eigen::Matrix<double, M, 6, Eigen::RowMajor>;
  using Block = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
  const Eigen::Map<const Eigen::Matrix<double, M, 1>> r(residuals);
  for (int a = 0; a < num_vars; ++a) {
    const int va = vars[a];
    const Eigen::Map<const Jacobian> J_a(var_jacobians[a]);
    Eigen::Map<Eigen::Matrix<double, 6, 1>>(gradient + tangent_offset_[va])
        .noalias() += w * (J_a.transpose() * r);
    if (hessian == nullptr) continue;
    for (int b = diagonal_only ? a : 0; b < (diagonal_only ? a + 1 : num_vars);
         ++b) {
      const int vb = vars[b];
      if (va > vb) continue;
      const Eigen::Map<const Jacobian> J_b(var_jacobians[b]);
      const int64_t offset =
          pair_hessian_offset_[pair_offset_[k] + a * num_vars + b];
      Eigen::Map<Block>(hessian + offset).noalias() +=
          w * (J_a.transpose() * J_b);
    }
  }
  return true;
}

void NllsEvaluator::AccumulatePerRow(
    int64_t k, int num_vars, const int* vars, double* const* var_jacobians,
    const double* residuals, const double* row_weights, int m, double* gradient,
    double* hessian, bool diagonal_only, double* scratch) const {
  const Eigen::Map<const Eigen::VectorXd> r(residuals, m);
  const Eigen::Map<const Eigen::VectorXd> w(row_weights, m);
  // W J_b for every variable block b, then J_a^T (W r) and J_a^T (W J_b).
  std::vector<double*> weighted(num_vars);
  double* next = scratch;
  for (int b = 0; b < num_vars; ++b) {
    const int tb = structure_.block_size(vars[b]);
    weighted[b] = next;
    Eigen::Map<MatrixRM>(next, m, tb).noalias() =
        w.asDiagonal() * Eigen::Map<const MatrixRM>(var_jacobians[b], m, tb);
    next += static_cast<int64_t>(m) * tb;
  }
  for (int a = 0; a < num_vars; ++a) {
    const int va = vars[a];
    const int ta = structure_.block_size(va);
    const Eigen::Map<const MatrixRM> J_a(var_jacobians[a], m, ta);
    const Eigen::Map<const MatrixRM> WJ_a(weighted[a], m, ta);
    Eigen::Map<Eigen::VectorXd>(gradient + tangent_offset_[va], ta).noalias() +=
        WJ_a.transpose() * r;
    if (hessian == nullptr) continue;
    for (int b = diagonal_only ? a : 0; b < (diagonal_only ? a + 1 : num_vars);
         ++b) {
      const int vb = vars[b];
      if (va > vb) continue;  // stored once, as (min, max)
      const int tb = structure_.block_size(vb);
      const Eigen::Map<const MatrixRM> WJ_b(weighted[b], m, tb);
      const int64_t offset =
          pair_hessian_offset_[pair_offset_[k] + a * num_vars + b];
      Eigen::Map<MatrixRM>(hessian + offset, ta, tb).noalias() +=
          J_a.transpose() * WJ_b;
    }
  }
}

void NllsEvaluator::AccumulateFactored(
    int64_t k, int rank, const double* U, double* const* factors,
    const double* residuals, const double* row_weights, int m, double* gradient,
    double* hessian, bool diagonal_only, std::vector<double>* scratch) const {
  const auto& term = problem_->residual_block(static_cast<int>(k));
  const Eigen::Map<const Eigen::VectorXd> r(residuals, m);
  const Eigen::Map<const Eigen::VectorXd> w(row_weights, m);
  scratch->resize(static_cast<size_t>(m) * rank);
  const Eigen::Map<const MatrixRM> u(U, m, rank);
  Eigen::Map<MatrixRM> wu(scratch->data(), m, rank);
  wu.noalias() = w.asDiagonal() * u;
  const Eigen::VectorXd s = wu.transpose() * r;
  Eigen::MatrixXd S;
  if (hessian != nullptr) S.noalias() = u.transpose() * wu;
  // The term's variable blocks, in term order (as pair_offset_ counts them).
  const int num_blocks = static_cast<int>(term.blocks.size());
  int vars[8];
  int block_of[8];
  int num_vars = 0;
  for (int b = 0; b < num_blocks; ++b) {
    const int var = variable_[term.blocks[b]];
    if (var < 0) continue;
    CHECK_LT(num_vars, 8) << "factored terms have at most 8 variable blocks";
    vars[num_vars] = var;
    block_of[num_vars] = b;
    ++num_vars;
  }
  for (int a = 0; a < num_vars; ++a) {
    const int va = vars[a];
    const int ta = structure_.block_size(va);
    const Eigen::Map<const MatrixRM> B_a(factors[block_of[a]], rank, ta);
    Eigen::Map<Eigen::VectorXd>(gradient + tangent_offset_[va], ta).noalias() +=
        B_a.transpose() * s;
    if (hessian == nullptr) continue;
    for (int b = diagonal_only ? a : 0; b < (diagonal_only ? a + 1 : num_vars);
         ++b) {
      const int vb = vars[b];
      if (va > vb) continue;  // stored once, as (min, max)
      const int tb = structure_.block_size(vb);
      const Eigen::Map<const MatrixRM> B_b(factors[block_of[b]], rank, tb);
      const int64_t offset =
          pair_hessian_offset_[pair_offset_[k] + a * num_vars + b];
      Eigen::Map<MatrixRM>(hessian + offset, ta, tb).noalias() +=
          B_a.transpose() * (S * B_b);
    }
  }
}

bool NllsEvaluator::EvaluateChunk(int64_t chunk, double* cost, double* gradient,
                                  double* hessian, bool diagonal_only,
                                  WeightedJacobian* jacobian) const {
  std::vector<const double*> parameters(max_blocks_per_term_);
  std::vector<double*> jacobians(max_blocks_per_term_);
  const bool need_jacobians = gradient != nullptr;
  std::vector<double> jacobian_scratch(need_jacobians ? max_jacobian_per_term_
                                                      : 0);
  std::vector<double> weighted_scratch;
  std::vector<double> residuals(max_residuals_per_term_);
  std::vector<double> row_weights;
  std::vector<int> vars(max_blocks_per_term_);
  std::vector<double*> var_jacobians(max_blocks_per_term_);
  std::vector<double> factor_u;
  std::vector<double> factor_values;
  std::vector<double*> factor_pointers(max_blocks_per_term_);
  double chunk_cost = 0.0;
  for (int64_t k = chunk_begin_[chunk]; k < chunk_begin_[chunk + 1]; ++k) {
    const auto& term = problem_->residual_block(static_cast<int>(k));
    const int m = term.term->NumResiduals();
    const int num_blocks = static_cast<int>(term.blocks.size());
    int64_t offset = 0;
    int num_vars = 0;
    for (int b = 0; b < num_blocks; ++b) {
      const auto& block = problem_->parameter_block(term.blocks[b]);
      parameters[b] = block.values;
      const int var = variable_[term.blocks[b]];
      if (need_jacobians && var >= 0) {
        jacobians[b] = jacobian_scratch.data() + offset;
        offset += static_cast<int64_t>(m) * block.tangent_size;
        vars[num_vars] = var;
        var_jacobians[num_vars] = jacobians[b];
        ++num_vars;
      } else {
        jacobians[b] = nullptr;
      }
    }
    // Factored Jacobians serve the assembled normal equations; the stored
    // (matrix-free) Jacobian takes the per-block path.
    const int rank = term.term->FactorRank();
    const bool factored = need_jacobians && jacobian == nullptr && rank > 0 &&
                          term.loss_scope == LossScope::kPerResidual;
    if (factored) {
      factor_u.resize(static_cast<size_t>(m) * rank);
      int64_t size = 0;
      for (int b = 0; b < num_blocks; ++b) {
        size += static_cast<int64_t>(rank) *
                problem_->parameter_block(term.blocks[b]).tangent_size;
      }
      factor_values.resize(size);
      double* next = factor_values.data();
      for (int b = 0; b < num_blocks; ++b) {
        factor_pointers[b] = next;
        next += static_cast<int64_t>(rank) *
                problem_->parameter_block(term.blocks[b]).tangent_size;
      }
      if (!term.term->EvaluateFactored(parameters.data(), residuals.data(),
                                       factor_u.data(),
                                       factor_pointers.data())) {
        return false;
      }
    } else if (!term.term->Evaluate(
                   parameters.data(), residuals.data(),
                   need_jacobians ? jacobians.data() : nullptr)) {
      return false;
    }
    const RobustLoss& loss = LossOf(static_cast<int>(k));
    if (term.loss_scope == LossScope::kPerResidual) {
      row_weights.resize(m);
      for (int row = 0; row < m; ++row) {
        const double s = residuals[row] * residuals[row];
        if (!std::isfinite(s)) return false;
        double rho[3];
        loss.Evaluate(s, rho);
        chunk_cost += 0.5 * term.weight * rho[0];
        row_weights[row] = term.weight * rho[1];
      }
      if (!need_jacobians) continue;
      if (factored) {
        AccumulateFactored(k, rank, factor_u.data(), factor_pointers.data(),
                           residuals.data(), row_weights.data(), m, gradient,
                           hessian, diagonal_only, &weighted_scratch);
        continue;
      }
      weighted_scratch.resize(offset);
      AccumulatePerRow(k, num_vars, vars.data(), var_jacobians.data(),
                       residuals.data(), row_weights.data(), m, gradient,
                       hessian, diagonal_only, weighted_scratch.data());
      if (jacobian != nullptr && num_vars > 0) {
        double* out = jacobian->values.data() + layout_[k].jacobian_offset;
        for (int a = 0; a < num_vars; ++a) {
          const int t = structure_.block_size(vars[a]);
          const double* in = var_jacobians[a];
          for (int row = 0; row < m; ++row) {
            const double sqrt_w = std::sqrt(std::max(row_weights[row], 0.0));
            for (int e = 0; e < t; ++e) {
              out[row * t + e] = sqrt_w * in[row * t + e];
            }
          }
          out += static_cast<int64_t>(m) * t;
        }
      }
      continue;
    }
    const Eigen::Map<const Eigen::VectorXd> r(residuals.data(), m);
    const double s = r.squaredNorm();
    if (!std::isfinite(s)) return false;
    double rho[3];
    loss.Evaluate(s, rho);
    chunk_cost += 0.5 * term.weight * rho[0];
    if (!need_jacobians) continue;
    const double w = term.weight * rho[1];
    // Fast paths for the bundling terms (1 or 3 residuals, 6-dof poses).
    if (m == 1 && AccumulateFixed<1>(k, num_vars, vars.data(),
                                     var_jacobians.data(), residuals.data(), w,
                                     gradient, hessian, diagonal_only)) {
      // done
    } else if (m == 3 &&
               AccumulateFixed<3>(k, num_vars, vars.data(),
                                  var_jacobians.data(), residuals.data(), w,
                                  gradient, hessian, diagonal_only)) {
      // done
    } else {
      for (int a = 0; a < num_vars; ++a) {
        const int va = vars[a];
        const int ta = structure_.block_size(va);
        const Eigen::Map<const MatrixRM> J_a(var_jacobians[a], m, ta);
        Eigen::Map<Eigen::VectorXd>(gradient + tangent_offset_[va], ta)
            .noalias() += w * (J_a.transpose() * r);
        if (hessian == nullptr) continue;
        for (int b = diagonal_only ? a : 0;
             b < (diagonal_only ? a + 1 : num_vars); ++b) {
          const int vb = vars[b];
          if (va > vb) continue;  // stored once, as (min, max)
          const int tb = structure_.block_size(vb);
          const Eigen::Map<const MatrixRM> J_b(var_jacobians[b], m, tb);
          const int64_t h_offset =
              pair_hessian_offset_[pair_offset_[k] + a * num_vars + b];
          Eigen::Map<MatrixRM>(hessian + h_offset, ta, tb).noalias() +=
              w * (J_a.transpose() * J_b);
        }
      }
    }
    if (jacobian != nullptr && num_vars > 0) {
      const double sqrt_w = std::sqrt(std::max(w, 0.0));
      double* out = jacobian->values.data() + layout_[k].jacobian_offset;
      for (int64_t e = 0; e < offset; ++e)
        out[e] = sqrt_w * jacobian_scratch[e];
    }
  }
  *cost = chunk_cost;
  return true;
}

bool NllsEvaluator::Cost(double* cost) const {
  const int64_t num_chunks = NumChunks();
  std::vector<double> costs(num_chunks, 0.0);
  std::vector<char> ok(num_chunks, 1);
  ParallelFor(0, num_chunks, ChunkThreads(), [&](int64_t chunk) {
    ok[chunk] =
        EvaluateChunk(chunk, &costs[chunk], nullptr, nullptr, false, nullptr);
  });
  double total = 0.0;
  for (int64_t c = 0; c < num_chunks; ++c) {
    if (!ok[c]) return false;
    total += costs[c];
  }
  *cost = total;
  return std::isfinite(total);
}

bool NllsEvaluator::Linearize(double* cost, Eigen::VectorXd* gradient,
                              BlockSparseSymmetricMatrix* H, bool diagonal_only,
                              WeightedJacobian* jacobian) const {
  CHECK(gradient != nullptr);
  const int64_t num_chunks = NumChunks();
  const int64_t n = num_effective_parameters_;
  chunk_gradient_.resize(num_chunks);
  chunk_hessian_.resize(num_chunks);
  if (jacobian != nullptr) jacobian->values.assign(jacobian_size_, 0.0);
  std::vector<double> costs(num_chunks, 0.0);
  std::vector<char> ok(num_chunks, 1);
  ParallelFor(0, num_chunks, ChunkThreads(), [&](int64_t chunk) {
    chunk_gradient_[chunk].assign(n, 0.0);
    if (H != nullptr) {
      chunk_hessian_[chunk].assign(chunk_hessian_size_[chunk], 0.0);
    }
    ok[chunk] =
        EvaluateChunk(chunk, &costs[chunk], chunk_gradient_[chunk].data(),
                      H != nullptr ? chunk_hessian_[chunk].data() : nullptr,
                      diagonal_only, jacobian);
  });
  double total = 0.0;
  for (int64_t c = 0; c < num_chunks; ++c) {
    if (!ok[c]) return false;
    total += costs[c];
  }
  *cost = total;
  gradient->setZero(n);
  double* g = gradient->data();
  ParallelForBlocks(
      0, n, kSumBlock,
      internal::ThreadsFor(n * num_chunks, internal::kMinParallelEntries,
                           num_threads_),
      [&](int64_t b, int64_t e, int64_t) {
        for (int64_t c = 0; c < num_chunks; ++c) {
          const double* src = chunk_gradient_[c].data();
          for (int64_t i = b; i < e; ++i) g[i] += src[i];
        }
      });
  if (H != nullptr) {
    CHECK_EQ(H->num_blocks(), structure_.num_blocks());
    const int num_h_blocks = structure_.num_blocks();
    ParallelFor(0, num_h_blocks,
                internal::ThreadsFor(num_h_blocks, kMinParallelHessianBlocks,
                                     num_threads_),
                [&](int64_t index) {
                  const auto& block = structure_.block(static_cast<int>(index));
                  const int64_t size =
                      static_cast<int64_t>(structure_.block_size(block.row)) *
                      structure_.block_size(block.col);
                  double* h = H->BlockValues(static_cast<int>(index));
                  for (int64_t i = 0; i < size; ++i) h[i] = 0.0;
                  for (int64_t s = source_begin_[index];
                       s < source_begin_[index + 1]; ++s) {
                    const double* src =
                        chunk_hessian_[sources_[s].first].data() +
                        sources_[s].second;
                    for (int64_t i = 0; i < size; ++i) h[i] += src[i];
                  }
                });
  }
  return std::isfinite(total) && gradient->allFinite();
}

void NllsEvaluator::MultiplyJtJ(const WeightedJacobian& jacobian,
                                const double* x, double* y) const {
  products_.assign(num_residuals_, 0.0);
  MultiplyJ(jacobian, x, products_.data());
  MultiplyJt(jacobian, products_.data(), y);
}

void NllsEvaluator::MultiplyJ(const WeightedJacobian& jacobian, const double* x,
                              double* y) const {
  // y_k = J_k x, per residual block.
  ParallelFor(0, NumChunks(), ChunkThreads(), [&](int64_t chunk) {
    for (int64_t k = chunk_begin_[chunk]; k < chunk_begin_[chunk + 1]; ++k) {
      const auto& term = problem_->residual_block(static_cast<int>(k));
      const int m = term.term->NumResiduals();
      Eigen::Map<Eigen::VectorXd> v(y + layout_[k].residual_offset, m);
      v.setZero();
      const double* J = jacobian.values.data() + layout_[k].jacobian_offset;
      for (int b : term.blocks) {
        const int var = variable_[b];
        if (var < 0) continue;
        const int t = structure_.block_size(var);
        v.noalias() +=
            Eigen::Map<const MatrixRM>(J, m, t) *
            Eigen::Map<const Eigen::VectorXd>(x + tangent_offset_[var], t);
        J += static_cast<int64_t>(m) * t;
      }
    }
  });
}

void NllsEvaluator::MultiplyJt(const WeightedJacobian& jacobian,
                               const double* v, double* y) const {
  // y_b = sum_k J_kb^T v_k, gathered per variable block in term order.
  ParallelFor(0, NumVariableBlocks(), BlockThreads(), [&](int64_t var) {
    const int t = structure_.block_size(var);
    Eigen::Map<Eigen::VectorXd> y_b(y + tangent_offset_[var], t);
    y_b.setZero();
    for (const auto& [k, offset] : block_terms_[var]) {
      const int m = problem_->residual_block(k).term->NumResiduals();
      y_b.noalias() +=
          Eigen::Map<const MatrixRM>(jacobian.values.data() + offset, m, t)
              .transpose() *
          Eigen::Map<const Eigen::VectorXd>(v + layout_[k].residual_offset, m);
    }
  });
}

bool NllsEvaluator::Residuals(Eigen::VectorXd* residuals) const {
  residuals->resize(num_residuals_);
  const int64_t num_chunks = NumChunks();
  std::vector<char> ok(num_chunks, 1);
  ParallelFor(0, num_chunks, ChunkThreads(), [&](int64_t chunk) {
    std::vector<const double*> parameters(max_blocks_per_term_);
    for (int64_t k = chunk_begin_[chunk]; k < chunk_begin_[chunk + 1]; ++k) {
      const auto& term = problem_->residual_block(static_cast<int>(k));
      for (size_t b = 0; b < term.blocks.size(); ++b) {
        parameters[b] = problem_->parameter_block(term.blocks[b]).values;
      }
      double* r = residuals->data() + layout_[k].residual_offset;
      if (!term.term->Evaluate(parameters.data(), r, nullptr)) {
        ok[chunk] = 0;
        return;
      }
      const double sqrt_w = std::sqrt(term.weight);
      for (int i = 0; i < term.term->NumResiduals(); ++i) r[i] *= sqrt_w;
    }
  });
  for (char c : ok) {
    if (!c) return false;
  }
  return residuals->allFinite();
}

std::vector<double> NllsEvaluator::GetState() const {
  std::vector<double> state(state_size_);
  for (size_t v = 0; v < variable_block_.size(); ++v) {
    const auto& block = problem_->parameter_block(variable_block_[v]);
    std::copy(block.values, block.values + block.size,
              state.begin() + state_offset_[v]);
  }
  return state;
}

void NllsEvaluator::SetState(const std::vector<double>& state) const {
  CHECK_EQ(static_cast<int64_t>(state.size()), state_size_);
  for (size_t v = 0; v < variable_block_.size(); ++v) {
    const auto& block = problem_->parameter_block(variable_block_[v]);
    std::copy(state.begin() + state_offset_[v],
              state.begin() + state_offset_[v] + block.size, block.values);
  }
}

void NllsEvaluator::SetStatePlus(const std::vector<double>& state,
                                 const Eigen::VectorXd& delta) const {
  CHECK_EQ(delta.size(), num_effective_parameters_);
  ParallelFor(0, NumVariableBlocks(), BlockThreads(), [&](int64_t v) {
    const auto& block = problem_->parameter_block(variable_block_[v]);
    const double* x = state.data() + state_offset_[v];
    const double* d = delta.data() + tangent_offset_[v];
    if (block.manifold != nullptr) {
      block.manifold->Plus(x, d, block.values);
    } else {
      for (int i = 0; i < block.size; ++i) block.values[i] = x[i] + d[i];
    }
  });
}

double NllsEvaluator::StateNorm(const std::vector<double>& state) {
  double sum = 0.0;
  for (double v : state) sum += v * v;
  return std::sqrt(sum);
}

Eigen::VectorXd NllsEvaluator::TangentMagnitudes(
    const std::vector<double>& state) const {
  CHECK_EQ(static_cast<int64_t>(state.size()), state_size_);
  Eigen::VectorXd magnitudes(num_effective_parameters_);
  for (int v = 0; v < NumVariableBlocks(); ++v) {
    const auto& block = problem_->parameter_block(variable_block_[v]);
    const int tangent_size =
        block.manifold != nullptr ? block.manifold->TangentSize() : block.size;
    for (int i = 0; i < tangent_size; ++i) {
      magnitudes[tangent_offset_[v] + i] =
          block.manifold != nullptr ? std::numeric_limits<double>::infinity()
                                    : std::abs(state[state_offset_[v] + i]);
    }
  }
  return magnitudes;
}

}  // namespace bundle
