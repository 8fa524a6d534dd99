// The bundling problem (DESIGN.md "The bundling problem", BundleFusion eq. 1):
//   E(T) = w_sparse  sum_sparse ρ_s(|T_i p_i - T_j p_j|^2)
//        + w_depth   sum_pairs sum_k ρ_d((n_i . (T_i^-1 T_j p_jk - p_i))^2)
//        + w_colour  sum_pairs sum_k ρ_c((G_i(π(T_i^-1 T_j p_jk)) - G_j(k))^2)
// over world_from_cam poses T (residuals/*.h for each term). Costs follow
// Ceres: each residual block adds 0.5 * weight * rho(|r|^2).
//
// A problem holds the poses (7 parameters each, on PoseManifold below), which
// are constant (the first pose by default: the gauge), the sparse
// correspondences, the dense frames (one DenseFrame per pose, or none) and
// the dense pairs, and the term weights and losses. BuildNllsProblem() turns
// it into the generic problem every solver of solvers/solver.h minimises: the
// hand-written solvers use the analytic Jacobians, Ceres the autodiff
// functors, over the same residuals.
//
// Its file format: libbundle/io/bundle_problem_io.h.
#ifndef LIBBUNDLE_BUNDLING_PROBLEM_BUNDLE_PROBLEM_H_
#define LIBBUNDLE_BUNDLING_PROBLEM_BUNDLE_PROBLEM_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "libbundle/geometry/dense_frame.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/geometry/pose_manifold.h"
#include "libbundle/util/status.h"
#include "residuals/dense_pair.h"
#include "residuals/dense_residual_options.h"
#include "residuals/noise_aware_keypoint_residual.h"
#include "solvers/block_sparse_matrix.h"
#include "solvers/nlls_problem.h"
#include "solvers/robust_loss.h"

namespace bundle {

// A world_from_cam pose block for the generic solvers: 7 parameters, the left
// update of libbundle/geometry/pose_manifold.h, and Ceres'
// ProductManifold<EigenQuaternionManifold, EuclideanManifold<3>>.
class PoseManifold final : public Manifold {
 public:
  int AmbientSize() const override { return kPoseParameterSize; }
  int TangentSize() const override { return kPoseTangentSize; }
  void Plus(const double* x, const double* delta,
            double* x_plus) const override;
  ceres::Manifold* CreateCeresManifold() const override;
};

// A matched keypoint pair lifted to 3-D in each camera.
struct SparseCorrespondence {
  int frame_i = 0;
  int frame_j = 0;
  Eigen::Vector3d point_in_cam_i = Eigen::Vector3d::Zero();  // metres
  Eigen::Vector3d point_in_cam_j = Eigen::Vector3d::Zero();
};

// Dense residuals of every (strided) pixel of frame j against frame i.
struct DensePair {
  int frame_i = 0;
  int frame_j = 0;
  // The photometric residual's scale of frame j's values in this pair, its
  // exposure ratio to frame i (BundleProblem::EstimateColorGains).
  double color_gain = 1.0;
};

struct BundleTermOptions {
  // Term weights (BundleFusion: sparse 1, depth ramped, colour 0.1); 0
  // leaves the term out.
  double sparse_weight = 1.0;
  double depth_weight = 1.0;
  double color_weight = 0.1;
  // Robust loss of each term; scales in residual units (metres for sparse
  // and depth, dense.photometric_signal for colour).
  RobustLoss sparse_loss;
  RobustLoss depth_loss;
  RobustLoss color_loss;
  // Association gating of the dense terms.
  DenseResidualOptions dense;
  // Use every k-th pixel of frame j (1 = all).
  int dense_pixel_stride = 1;
  // Sparse residuals whitened by the depth-sensor noise of their keypoints
  // (residuals/noise_aware_keypoint_residual.h; dimensionless, the sqrt
  // information taken at the poses when BuildNllsProblem runs); false: the
  // plain world-frame difference in metres.
  bool sparse_noise_aware = false;
  KeypointNoiseModel sparse_noise;
  // Divide each term's weight by its number of residual rows (3 per sparse
  // correspondence, 1 per dense pixel), so a weight is that of the term's
  // mean squared residual and adding pixels or matches does not re-weight
  // the energy (the weight is then 1 / sigma^2 of one row); false: weights
  // apply per row (BundleFusion).
  bool normalize_terms = false;

  // Message names the key, e.g. "bundle.depth_weight = -1; must be >= 0".
  bool Validate(std::string* error) const;
};

// A robust standard deviation of one residual row of each term
// (BundleProblem::EstimateTermSigmas), in the term's residual units:
// sparse whitened (sparse_noise_aware) or metres, depth metres, colour
// dense.photometric_signal. 0 with 0 rows: the term is off (weight 0) or has
// no rows that count.
struct TermSigmas {
  double sparse = 0.0;
  double depth = 0.0;
  double color = 0.0;
  // The root mean square of the same rows, outliers included (the sigma
  // for Gaussian rows; a heavy tail shows as rms > sigma).
  double sparse_rms = 0.0;
  double depth_rms = 0.0;
  double color_rms = 0.0;
  int64_t sparse_rows = 0;
  int64_t depth_rows = 0;
  int64_t color_rows = 0;
};

class BundleProblem {
 public:
  BundleProblem() = default;
  // `world_from_cam` initial poses; pose 0 constant.
  explicit BundleProblem(const std::vector<Pose3d>& world_from_cam);

  int NumPoses() const { return static_cast<int>(poses_.size()); }
  Pose3d pose(int i) const { return Pose3d::FromParameters(poses_[i].data()); }
  void SetPose(int i, const Pose3d& world_from_cam) {
    world_from_cam.ToParameters(poses_[i].data());
  }
  std::vector<Pose3d> Poses() const;
  bool IsConstant(int i) const { return constant_[i] != 0; }
  void SetConstant(int i, bool constant) { constant_[i] = constant ? 1 : 0; }
  // Appends a pose (not constant); returns its index.
  int AddPose(const Pose3d& world_from_cam);

  std::vector<SparseCorrespondence>& sparse() { return sparse_; }
  const std::vector<SparseCorrespondence>& sparse() const { return sparse_; }
  std::vector<DensePair>& dense_pairs() { return dense_pairs_; }
  const std::vector<DensePair>& dense_pairs() const { return dense_pairs_; }
  // One per pose when dense pairs are used.
  std::vector<DenseFrame>& dense_frames() { return dense_frames_; }
  const std::vector<DenseFrame>& dense_frames() const { return dense_frames_; }
  BundleTermOptions& terms() { return terms_; }
  const BundleTermOptions& terms() const { return terms_; }

  // Sets every dense pair's color_gain to the exposure ratio of its
  // colour pixels at the current poses (EstimatePhotometricGain with
  // terms().dense); pairs without colour pixels get 1.
  void EstimateColorGains();

  // Each term's noise at the current poses (variance-component estimation
  // with a robust scale): 1.4826 x the median |r| over the term's rows, the
  // standard deviation of zero-mean Gaussian rows, unmoved by up to half of
  // them being outliers. The rows that count: every sparse row (3 per
  // correspondence) and the dense rows with an association (the others are
  // zero); terms with weight 0 are not evaluated. Weights do not enter.
  TermSigmas EstimateTermSigmas() const;

  // Checks the data: indices, dense frame count and sizes, and the term
  // options (BundleTermOptions::Validate). DataError / InvalidArgument naming
  // the entry. (Not a Validate(): those check options, STYLE.md.)
  Status CheckConsistency() const;

  // The generic problem over this problem's pose parameters (which it points
  // into: keep this object alive and unmoved while solving). One residual
  // block per sparse correspondence; per dense pair at most one depth and one
  // colour block, with one residual row per (strided) pixel of j with valid
  // depth (and normal for depth, gradient for colour) and the term's loss
  // applied per row (LossScope::kPerResidual), so the cost is the same as
  // with one block per pixel. Memory: the blocks hold pixel indices (4 bytes
  // per dense residual) and point into dense_frames().
  NllsProblem BuildNllsProblem() const;

  // The association of the dense rows (residuals/dense_pair.h), per dense
  // residual block of BuildNllsProblem() in its order, per row.
  using DenseAssociations = std::vector<std::vector<DenseAssociation>>;
  // The live association at the current poses.
  DenseAssociations AssociateDense() const;
  // As BuildNllsProblem(), with the dense rows' association frozen at
  // `frozen` (from AssociateDense() of this problem, any poses; null: live):
  // the dense residuals are then smooth in the poses, and at poses whose
  // live association is `frozen` the cost is the live cost. Such a problem
  // has no Ceres cost functions. CHECK-fails on an association of another
  // problem (other pairs, pixels or terms).
  NllsProblem BuildNllsProblem(const DenseAssociations* frozen) const;

  // Cost, gradient and 6x6-block normal equations at the current poses
  // (NllsEvaluator: parallel, deterministic).
  struct Linearization {
    double cost = 0.0;
    Eigen::VectorXd gradient;  // 6 per non-constant pose, in pose order
    // J^T W J over the non-constant poses (ToDense() for a dense copy).
    BlockSparseSymmetricMatrix normal_equations;
  };
  bool Linearize(int num_threads, Linearization* out) const;

 private:
  // Mutable: the NllsProblem's blocks point here and solvers write them.
  mutable std::vector<std::array<double, 7>> poses_;
  std::vector<char> constant_;
  std::vector<SparseCorrespondence> sparse_;
  std::vector<DensePair> dense_pairs_;
  std::vector<DenseFrame> dense_frames_;
  BundleTermOptions terms_;
};

// The number of rows whose association differs (same problem; CHECKs the
// shapes).
int64_t CountAssociationChanges(const BundleProblem::DenseAssociations& a,
                                const BundleProblem::DenseAssociations& b);

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_PROBLEM_BUNDLE_PROBLEM_H_
