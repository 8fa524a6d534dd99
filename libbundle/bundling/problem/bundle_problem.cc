#include "libbundle/bundling/problem/bundle_problem.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <glog/logging.h>

#include "libbundle/util/string_util.h"
#include "libbundle/util/validation.h"
#include "residuals/noise_aware_keypoint_residual.h"
#include "residuals/photometric_residual.h"
#include "residuals/point_to_plane_residual.h"
#include "residuals/sparse_keypoint_residual.h"
#include "solvers/nlls_evaluator.h"

namespace bundle {

void PoseManifold::Plus(const double* x, const double* delta,
                        double* x_plus) const {
  PosePlus(x, delta, x_plus);
}

ceres::Manifold* PoseManifold::CreateCeresManifold() const {
  using CeresPoseManifold =
      ceres::ProductManifold<ceres::EigenQuaternionManifold,
                             ceres::EuclideanManifold<3>>;
  return new CeresPoseManifold(ceres::EigenQuaternionManifold(),
                               ceres::EuclideanManifold<3>());
}
namespace {

// A two-pose analytic residual (Evaluate(pose_i, pose_j, r, J_i, J_j)) as a
// generic term; `create_ceres` makes the autodiff sibling.
template <typename Analytic, typename MakeCeres>
class PosePairTerm final : public ResidualTerm {
 public:
  PosePairTerm(Analytic analytic, MakeCeres make_ceres)
      : analytic_(std::move(analytic)), make_ceres_(std::move(make_ceres)) {}
  int NumResiduals() const override { return Analytic::kNumResiduals; }
  bool Evaluate(const double* const* parameters, double* residuals,
                double* const* jacobians) const override {
    return analytic_.Evaluate(parameters[0], parameters[1], residuals,
                              jacobians != nullptr ? jacobians[0] : nullptr,
                              jacobians != nullptr ? jacobians[1] : nullptr);
  }
  ceres::CostFunction* CreateCeresCostFunction() const override {
    return make_ceres_(analytic_);
  }

 private:
  const Analytic analytic_;
  const MakeCeres make_ceres_;
};

template <typename Analytic, typename MakeCeres>
std::unique_ptr<ResidualTerm> MakeTerm(Analytic analytic,
                                       MakeCeres make_ceres) {
  return std::make_unique<PosePairTerm<Analytic, MakeCeres>>(
      std::move(analytic), std::move(make_ceres));
}

// The dense residuals of one family (PairAnalytic: PointToPlanePairAnalytic
// or PhotometricPairAnalytic, residuals/dense_pair.h, which also creates the
// family's autodiff functor per row) of frame j's selected pixels against
// frame i: one residual row per pixel, evaluated in one loop by the
// per-pixel maths, no heap object per pixel. The problem applies the robust
// loss per row (LossScope::kPerResidual), so costs and derivatives equal
// those of one block per pixel. The Jacobians are factored (J_b = U B_b,
// dense_pair.h), which the evaluator uses for the normal equations. With a
// frozen association the rows keep it (and Ceres gets no cost function).
class DenseTerm : public ResidualTerm {
 public:
  // The association of every row at `parameters` (the live one) and, when
  // `residuals` is not null, the rows' residuals.
  virtual void Associate(const double* const* parameters,
                         DenseAssociation* association,
                         double* residuals) const = 0;
};

template <typename PairAnalytic>
class DensePairTerm final : public DenseTerm {
 public:
  DensePairTerm(PairAnalytic pair, std::vector<int> pixels,
                std::vector<DenseAssociation> frozen)
      : pixels_(std::move(pixels)),
        pair_(std::move(pair)),
        frozen_(std::move(frozen)) {
    CHECK(frozen_.empty() || frozen_.size() == pixels_.size());
  }
  int NumResiduals() const override { return static_cast<int>(pixels_.size()); }
  bool Evaluate(const double* const* parameters, double* residuals,
                double* const* jacobians) const override {
    const int m = NumResiduals();
    const bool any_jacobian =
        jacobians != nullptr &&
        (jacobians[0] != nullptr || jacobians[1] != nullptr);
    if (!any_jacobian) {
      pair_.Evaluate(parameters[0], parameters[1], pixels_.data(), m, Frozen(),
                     residuals, nullptr, nullptr);
      return true;
    }
    using MatrixRM =
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    std::vector<double> u(static_cast<size_t>(kDensePairFactorRank) * m);
    pair_.Evaluate(parameters[0], parameters[1], pixels_.data(), m, Frozen(),
                   residuals, u.data(), nullptr);
    double factors[2][kDensePairFactorRank * 6];
    DensePairJacobianFactors(parameters[0], parameters[1], factors[0],
                             factors[1]);
    const Eigen::Map<const MatrixRM> U(u.data(), m, kDensePairFactorRank);
    for (int b = 0; b < 2; ++b) {
      if (jacobians[b] == nullptr) continue;
      Eigen::Map<MatrixRM>(jacobians[b], m, 6).noalias() =
          U * Eigen::Map<const MatrixRM>(factors[b], kDensePairFactorRank, 6);
    }
    return true;
  }
  int FactorRank() const override { return kDensePairFactorRank; }
  bool EvaluateFactored(const double* const* parameters, double* residuals,
                        double* U, double* const* factors) const override {
    pair_.Evaluate(parameters[0], parameters[1], pixels_.data(), NumResiduals(),
                   Frozen(), residuals, U, nullptr);
    DensePairJacobianFactors(parameters[0], parameters[1], factors[0],
                             factors[1]);
    return true;
  }
  ceres::CostFunction* CreateCeresRowCostFunction(int row) const override {
    if (!frozen_.empty()) return nullptr;
    return pair_.CreateCostFunction(pixels_[row]);
  }
  void Associate(const double* const* parameters, DenseAssociation* association,
                 double* residuals) const override {
    std::vector<double> scratch;
    if (residuals == nullptr) {
      scratch.resize(pixels_.size());
      residuals = scratch.data();
    }
    pair_.Evaluate(parameters[0], parameters[1], pixels_.data(), NumResiduals(),
                   nullptr, residuals, nullptr, association);
  }

 private:
  const DenseAssociation* Frozen() const {
    return frozen_.empty() ? nullptr : frozen_.data();
  }

  const std::vector<int> pixels_;  // pixel indices of frame j
  const PairAnalytic pair_;
  const std::vector<DenseAssociation> frozen_;  // empty: live
};

using DepthPairTerm = DensePairTerm<PointToPlanePairAnalytic>;
using ColorPairTerm = DensePairTerm<PhotometricPairAnalytic>;

// A pixel of frame j the colour term uses: on a smooth surface, with
// gradients (photometric_residual.h).
bool IsColorPixel(const DenseFrame& frame_j, int pixel) {
  return internal::OnSmoothSurface(frame_j, pixel) &&
         std::isfinite(frame_j.gradient_u[pixel]) &&
         std::isfinite(frame_j.gradient_v[pixel]);
}

double Rms(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return std::sqrt(sum / static_cast<double>(values.size()));
}

// 1.4826 x the median of |values| (0 for none); reorders `values`.
double RobustSigma(std::vector<double>* values) {
  if (values->empty()) return 0.0;
  for (double& v : *values) v = std::abs(v);
  const auto middle = values->begin() + values->size() / 2;
  std::nth_element(values->begin(), middle, values->end());
  double median = *middle;
  if (values->size() % 2 == 0) {
    median = 0.5 * (median + *std::max_element(values->begin(), middle));
  }
  return 1.4826 * median;
}

}  // namespace

bool BundleTermOptions::Validate(std::string* error) const {
  const std::pair<const char*, double> weights[] = {
      {"sparse_weight", sparse_weight},
      {"depth_weight", depth_weight},
      {"color_weight", color_weight}};
  for (const auto& [name, value] : weights) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return Fail(error, std::string("bundle.") + name + " = " +
                             FormatDouble(value, 6) +
                             "; must be a finite number >= 0");
    }
  }
  const std::pair<const char*, const RobustLoss*> losses[] = {
      {"bundle.sparse_loss_", &sparse_loss},
      {"bundle.depth_loss_", &depth_loss},
      {"bundle.color_loss_", &color_loss}};
  std::string child;
  for (const auto& [prefix, loss] : losses) {
    if (!ValidateChild(loss->Validate(&child), prefix, child, error)) {
      return false;
    }
  }
  if (!dense.Validate(error) ||
      !ValidateChild(sparse_noise.Validate(&child), "bundle.sparse_noise.",
                     child, error)) {
    return false;
  }
  if (dense_pixel_stride < 1) {
    return Fail(error, "bundle.dense_pixel_stride = " +
                           std::to_string(dense_pixel_stride) +
                           "; must be >= 1");
  }
  return true;
}

BundleProblem::BundleProblem(const std::vector<Pose3d>& world_from_cam) {
  for (const Pose3d& pose : world_from_cam) AddPose(pose);
  if (!constant_.empty()) constant_[0] = 1;
}

int BundleProblem::AddPose(const Pose3d& world_from_cam) {
  poses_.emplace_back();
  world_from_cam.ToParameters(poses_.back().data());
  constant_.push_back(0);
  return NumPoses() - 1;
}

std::vector<Pose3d> BundleProblem::Poses() const {
  std::vector<Pose3d> poses;
  for (int i = 0; i < NumPoses(); ++i) poses.push_back(pose(i));
  return poses;
}

Status BundleProblem::CheckConsistency() const {
  std::string error;
  if (!terms_.Validate(&error)) return InvalidArgument(error);
  const int n = NumPoses();
  auto bad_index = [n](int i) { return i < 0 || i >= n; };
  for (size_t k = 0; k < sparse_.size(); ++k) {
    const auto& c = sparse_[k];
    if (bad_index(c.frame_i) || bad_index(c.frame_j) ||
        c.frame_i == c.frame_j) {
      return DataError("sparse correspondence " + std::to_string(k) +
                       ": frames " + std::to_string(c.frame_i) + ", " +
                       std::to_string(c.frame_j) + " invalid for " +
                       std::to_string(n) + " poses");
    }
    if (!c.point_in_cam_i.allFinite() || !c.point_in_cam_j.allFinite()) {
      return DataError("sparse correspondence " + std::to_string(k) +
                       ": non-finite point");
    }
  }
  if (!dense_pairs_.empty() && static_cast<int>(dense_frames_.size()) != n) {
    return DataError("dense pairs need one dense frame per pose: " +
                     std::to_string(dense_frames_.size()) + " frames for " +
                     std::to_string(n) + " poses");
  }
  for (size_t k = 0; k < dense_frames_.size(); ++k) {
    if (!dense_frames_[k].Validate(&error)) {
      return DataError("dense frame " + std::to_string(k) + ": " + error);
    }
  }
  for (size_t k = 0; k < dense_pairs_.size(); ++k) {
    const auto& p = dense_pairs_[k];
    if (bad_index(p.frame_i) || bad_index(p.frame_j) ||
        p.frame_i == p.frame_j) {
      return DataError("dense pair " + std::to_string(k) + ": frames " +
                       std::to_string(p.frame_i) + ", " +
                       std::to_string(p.frame_j) + " invalid for " +
                       std::to_string(n) + " poses");
    }
    if (!(p.color_gain > 0.0 && std::isfinite(p.color_gain))) {
      return DataError("dense pair " + std::to_string(k) + ": color_gain " +
                       FormatDouble(p.color_gain, 6) + " must be > 0");
    }
  }
  return Status::Ok();
}

NllsProblem BundleProblem::BuildNllsProblem() const {
  return BuildNllsProblem(nullptr);
}

NllsProblem BundleProblem::BuildNllsProblem(
    const DenseAssociations* frozen) const {
  NllsProblem problem;
  auto manifold = std::make_shared<PoseManifold>();
  for (int i = 0; i < NumPoses(); ++i) {
    problem.AddParameterBlock(poses_[i].data(), 7, manifold);
    if (IsConstant(i)) problem.SetParameterBlockConstant(i);
  }
  // Per-term weights: per row, or divided by the term's row count.
  auto term_weight = [this](double weight, size_t rows) {
    if (!terms_.normalize_terms || rows == 0) return weight;
    return weight / static_cast<double>(rows);
  };
  if (terms_.sparse_weight > 0.0) {
    const double weight = term_weight(terms_.sparse_weight, 3 * sparse_.size());
    for (const SparseCorrespondence& c : sparse_) {
      if (terms_.sparse_noise_aware) {
        const Matrix3d sqrt_information = KeypointSqrtInformation(
            pose(c.frame_i).RotationMatrix(), c.point_in_cam_i,
            pose(c.frame_j).RotationMatrix(), c.point_in_cam_j,
            terms_.sparse_noise);
        problem.AddResidualBlock(
            MakeTerm(NoiseAwareKeypointResidualAnalytic(
                         c.point_in_cam_i, c.point_in_cam_j, sqrt_information),
                     [](const NoiseAwareKeypointResidualAnalytic& a) {
                       return NoiseAwareKeypointResidual::Create(
                           a.plain.point_in_cam_i, a.plain.point_in_cam_j,
                           a.sqrt_information);
                     }),
            {c.frame_i, c.frame_j}, weight, terms_.sparse_loss);
        continue;
      }
      problem.AddResidualBlock(
          MakeTerm(SparseKeypointResidualAnalytic(c.point_in_cam_i,
                                                  c.point_in_cam_j),
                   [](const SparseKeypointResidualAnalytic& a) {
                     return SparseKeypointResidual::Create(a.point_in_cam_i,
                                                           a.point_in_cam_j);
                   }),
          {c.frame_i, c.frame_j}, weight, terms_.sparse_loss);
    }
  }
  const int stride = terms_.dense_pixel_stride;
  const DenseResidualOptions& dense = terms_.dense;
  // Pixels of each pair first, so that the normalised weights know the row
  // counts.
  std::vector<std::vector<int>> depth_pixels(dense_pairs_.size());
  std::vector<std::vector<int>> color_pixels(dense_pairs_.size());
  size_t num_depth = 0;
  size_t num_color = 0;
  for (size_t p = 0; p < dense_pairs_.size(); ++p) {
    const DensePair& pair = dense_pairs_[p];
    const DenseFrame* frame_i = &dense_frames_[pair.frame_i];
    const DenseFrame* frame_j = &dense_frames_[pair.frame_j];
    const bool depth = terms_.depth_weight > 0.0 && !frame_j->normals.empty() &&
                       !frame_i->normals.empty();
    const bool color = terms_.color_weight > 0.0 &&
                       !frame_j->gradient_u.empty() &&
                       !frame_i->gradient_u.empty();
    for (int pixel = 0; pixel < frame_j->NumPixels(); pixel += stride) {
      if (!frame_j->HasValidDepth(pixel)) continue;
      if (depth && frame_j->HasValidNormal(pixel))
        depth_pixels[p].push_back(pixel);
      if (color && IsColorPixel(*frame_j, pixel)) {
        color_pixels[p].push_back(pixel);
      }
    }
    num_depth += depth_pixels[p].size();
    num_color += color_pixels[p].size();
  }
  const double depth_weight = term_weight(terms_.depth_weight, num_depth);
  const double color_weight = term_weight(terms_.color_weight, num_color);
  size_t dense_block = 0;
  // The frozen association of the next dense block (empty: live).
  auto next_frozen = [&](size_t rows) {
    std::vector<DenseAssociation> association;
    if (frozen != nullptr) {
      CHECK_LT(dense_block, frozen->size())
          << "frozen association of another problem";
      association = (*frozen)[dense_block];
      CHECK_EQ(association.size(), rows)
          << "frozen association of another problem (dense block "
          << dense_block << ")";
    }
    ++dense_block;
    return association;
  };
  for (size_t p = 0; p < dense_pairs_.size(); ++p) {
    const DensePair& pair = dense_pairs_[p];
    const DenseFrame* frame_i = &dense_frames_[pair.frame_i];
    const DenseFrame* frame_j = &dense_frames_[pair.frame_j];
    if (!depth_pixels[p].empty()) {
      std::vector<DenseAssociation> association =
          next_frozen(depth_pixels[p].size());
      problem.AddResidualBlock(
          std::make_unique<DepthPairTerm>(
              PointToPlanePairAnalytic(frame_i, frame_j, dense),
              std::move(depth_pixels[p]), std::move(association)),
          {pair.frame_i, pair.frame_j}, depth_weight, terms_.depth_loss,
          LossScope::kPerResidual);
    }
    if (!color_pixels[p].empty()) {
      std::vector<DenseAssociation> association =
          next_frozen(color_pixels[p].size());
      problem.AddResidualBlock(
          std::make_unique<ColorPairTerm>(
              PhotometricPairAnalytic(frame_i, frame_j, dense, pair.color_gain),
              std::move(color_pixels[p]), std::move(association)),
          {pair.frame_i, pair.frame_j}, color_weight, terms_.color_loss,
          LossScope::kPerResidual);
    }
  }
  CHECK(frozen == nullptr || dense_block == frozen->size())
      << "frozen association of another problem";
  return problem;
}

void BundleProblem::EstimateColorGains() {
  const int stride = std::max(1, terms_.dense_pixel_stride);
  for (DensePair& pair : dense_pairs_) {
    const DenseFrame& frame_i = dense_frames_[pair.frame_i];
    const DenseFrame& frame_j = dense_frames_[pair.frame_j];
    pair.color_gain = 1.0;
    if (frame_i.gradient_u.empty() || frame_j.gradient_u.empty()) continue;
    std::vector<int> pixels;
    for (int pixel = 0; pixel < frame_j.NumPixels(); pixel += stride) {
      if (IsColorPixel(frame_j, pixel)) pixels.push_back(pixel);
    }
    pair.color_gain =
        EstimatePhotometricGain(frame_i, frame_j, poses_[pair.frame_i].data(),
                                poses_[pair.frame_j].data(), pixels.data(),
                                static_cast<int>(pixels.size()), terms_.dense);
  }
}

TermSigmas BundleProblem::EstimateTermSigmas() const {
  const NllsProblem problem = BuildNllsProblem();
  std::vector<double> sparse_rows;
  std::vector<double> depth_rows;
  std::vector<double> color_rows;
  std::vector<double> residuals;
  std::vector<DenseAssociation> association;
  for (int k = 0; k < problem.NumResidualBlocks(); ++k) {
    const auto& block = problem.residual_block(k);
    const double* parameters[2] = {poses_[block.blocks[0]].data(),
                                   poses_[block.blocks[1]].data()};
    const int rows = block.term->NumResiduals();
    residuals.resize(rows);
    const auto* dense = dynamic_cast<const DenseTerm*>(block.term.get());
    if (dense == nullptr) {
      CHECK(block.term->Evaluate(parameters, residuals.data(), nullptr));
      sparse_rows.insert(sparse_rows.end(), residuals.begin(), residuals.end());
      continue;
    }
    association.resize(rows);
    dense->Associate(parameters, association.data(), residuals.data());
    std::vector<double>& out =
        dynamic_cast<const DepthPairTerm*>(dense) != nullptr ? depth_rows
                                                             : color_rows;
    for (int row = 0; row < rows; ++row) {
      if (association[row] != kNoAssociation) out.push_back(residuals[row]);
    }
  }
  TermSigmas sigmas;
  sigmas.sparse_rows = static_cast<int64_t>(sparse_rows.size());
  sigmas.depth_rows = static_cast<int64_t>(depth_rows.size());
  sigmas.color_rows = static_cast<int64_t>(color_rows.size());
  sigmas.sparse_rms = Rms(sparse_rows);
  sigmas.depth_rms = Rms(depth_rows);
  sigmas.color_rms = Rms(color_rows);
  sigmas.sparse = RobustSigma(&sparse_rows);
  sigmas.depth = RobustSigma(&depth_rows);
  sigmas.color = RobustSigma(&color_rows);
  return sigmas;
}

BundleProblem::DenseAssociations BundleProblem::AssociateDense() const {
  const NllsProblem problem = BuildNllsProblem();
  DenseAssociations out;
  for (int k = 0; k < problem.NumResidualBlocks(); ++k) {
    const auto& block = problem.residual_block(k);
    const auto* dense = dynamic_cast<const DenseTerm*>(block.term.get());
    if (dense == nullptr) continue;
    const double* parameters[2] = {poses_[block.blocks[0]].data(),
                                   poses_[block.blocks[1]].data()};
    out.emplace_back(dense->NumResiduals());
    dense->Associate(parameters, out.back().data(), nullptr);
  }
  return out;
}

int64_t CountAssociationChanges(const BundleProblem::DenseAssociations& a,
                                const BundleProblem::DenseAssociations& b) {
  CHECK_EQ(a.size(), b.size()) << "associations of different problems";
  int64_t changes = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    CHECK_EQ(a[k].size(), b[k].size()) << "associations of different problems";
    for (size_t row = 0; row < a[k].size(); ++row) {
      if (a[k][row] != b[k][row]) ++changes;
    }
  }
  return changes;
}

bool BundleProblem::Linearize(int num_threads, Linearization* out) const {
  const NllsProblem problem = BuildNllsProblem();
  const NllsEvaluator evaluator(&problem, num_threads);
  BlockSparseSymmetricMatrix H = evaluator.CreateHessian();
  if (!evaluator.Linearize(&out->cost, &out->gradient, &H, false, nullptr)) {
    return false;
  }
  out->normal_equations = std::move(H);
  return true;
}

}  // namespace bundle
