// Dense rigid alignment of depth frames and point clouds: the ICP family
// with each choice of Rusinkiewicz & Levoy's taxonomy ("Efficient variants of
// the ICP algorithm", 3DIM 2001) a config value.
//
// One iteration: select source samples (once per pyramid level), transform
// them by the current target_from_source, associate each with a target point,
// reject incompatible pairs, and minimise the metric over the pose:
//
//   point_to_point      sum |T p - q|^2, closed form (Horn/Kabsch through
//                       AlignPoints, libbundle/geometry/alignment.h);
//   point_to_plane      sum (n_q . (T p - q))^2 linearised with small angles
//                       (Chen & Medioni 1992; KinectFusion, Newcombe 2011):
//                       one 6x6 Gauss-Newton step per association;
//   point_to_plane_lm   the same energy minimised on SE(3) by Levenberg-
//                       Marquardt (exact exp update, several damped steps per
//                       association);
//   symmetric           sum ((T p - q) . (n_p + n_q))^2 in Rusinkiewicz's
//                       rotate-halfway linearisation ("A symmetric objective
//                       function for ICP", TOG 2019, eq. 9-10).
//
// With color_weight > 0 (point_to_plane and symmetric, projective
// association, both frames with intensity) every pair adds the photometric
// residual color_weight * (I_target(pi(T p)) - I_source(p)), linearised with
// the target's image gradient (dense RGB-D odometry in the style of Kerl et
// al. 2013 / Park et al. 2017); it constrains the motions that geometry leaves
// free (a textured wall).
//
// Increments are applied on the left: T <- Exp(omega, t) * T, with T =
// target_from_source. Pyramid levels run coarsest first; level 0 is the
// input resolution.
#ifndef LIBBUNDLE_TRACKING_ICP_H_
#define LIBBUNDLE_TRACKING_ICP_H_

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/eigen_types.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/util/enum_names.h"
#include "libbundle/util/status.h"

namespace bundle {

// Which source points take part (chosen once per level).
enum class IcpSampling {
  kAll,      // every valid point
  kUniform,  // a regular pixel grid (every k-th point for clouds)
  kRandom,   // a uniform random subset (seeded; deterministic)
  // Normal-space sampling (Rusinkiewicz & Levoy 2001): normals are binned on
  // the sphere and samples drawn evenly from the bins.
  kNormalSpace,
  // Stable / covariance sampling (Gelfand, Ikemoto, Rusinkiewicz & Levoy,
  // "Geometrically stable sampling for the ICP algorithm", 3DIM 2003):
  // greedily balances the samples' constraints over the eigenvectors of the
  // 6x6 point-to-plane covariance so that every degree of freedom is pinned.
  kStable,
};

enum class IcpAssociation {
  kProjective,       // project into the target's image, take that pixel
  kNearestNeighbor,  // exact nearest target point (FLANN kd-tree)
};

enum class IcpMetric {
  kPointToPoint,
  kPointToPlane,
  kPointToPlaneLm,
  kSymmetric,
};

inline constexpr EnumName<IcpSampling> kIcpSamplingNames[] = {
    {IcpSampling::kAll, "all"},
    {IcpSampling::kUniform, "uniform"},
    {IcpSampling::kRandom, "random"},
    {IcpSampling::kNormalSpace, "normal_space"},
    {IcpSampling::kStable, "stable"}};

inline constexpr EnumName<IcpAssociation> kIcpAssociationNames[] = {
    {IcpAssociation::kProjective, "projective"},
    {IcpAssociation::kNearestNeighbor, "nearest_neighbor"}};

inline constexpr EnumName<IcpMetric> kIcpMetricNames[] = {
    {IcpMetric::kPointToPoint, "point_to_point"},
    {IcpMetric::kPointToPlane, "point_to_plane"},
    {IcpMetric::kPointToPlaneLm, "point_to_plane_lm"},
    {IcpMetric::kSymmetric, "symmetric"}};

// Config names: "all", "uniform", "random", "normal_space", "stable";
// "projective", "nearest_neighbor"; "point_to_point", "point_to_plane",
// "point_to_plane_lm", "symmetric". FromString returns false for others.
const char* IcpSamplingName(IcpSampling sampling);
const char* IcpAssociationName(IcpAssociation association);
const char* IcpMetricName(IcpMetric metric);
bool IcpSamplingFromString(const std::string& name, IcpSampling* sampling);
bool IcpAssociationFromString(const std::string& name,
                              IcpAssociation* association);
bool IcpMetricFromString(const std::string& name, IcpMetric* metric);

struct IcpOptions {
  // Pyramid levels, >= 1 (KinectFusion: 3). Level l has the input size / 2^l.
  int num_levels = 3;
  // Iterations at each level, finest (level 0) first; one entry per level
  // (KinectFusion: 10, 5, 4).
  std::vector<int> iterations_per_level = {10, 5, 4};

  IcpSampling sampling = IcpSampling::kAll;
  // Samples per level for every sampling but kAll (all points when fewer are
  // valid), > 0.
  int num_samples = 4000;
  // Bins per quarter circle of the normal sphere for kNormalSpace, > 0.
  int normal_space_bins = 4;
  // Seed of kRandom and kNormalSpace.
  uint32_t random_seed = 0;

  IcpAssociation association = IcpAssociation::kProjective;
  IcpMetric metric = IcpMetric::kPointToPlane;
  // point_to_point pairs p with the closest point of the target *surface*
  // (Besl & McKay 1992), the foot of p on the tangent plane at its partner q,
  // instead of the sample q itself: without it the closed-form step stalls
  // once the error is below the target's sample spacing.
  bool point_to_point_on_surface = true;

  // Rejection of pairs. Point distance |T p - q| above this, metres, > 0
  // (KinectFusion: 0.1). Applied at every level.
  double max_distance = 0.1;
  // Angle between the transformed source normal and the target normal,
  // degrees, in (0, 180]; 180 disables (KinectFusion: 20).
  double max_normal_angle_deg = 30.0;
  // |I_target - I_source| above this (intensity in [0, 1]) rejects the pair
  // when both have intensity; >= 1 disables.
  double max_color_difference = 1.0;
  // Projective association only: projections within this many pixels of the
  // image border are rejected (at level 0; scaled down with the level), >= 0.
  int border_pixels = 2;
  // Pairs farther than this factor times the median pair distance are
  // rejected (Masuda's median-based rejection); 0 disables, else >= 1.
  double median_rejection_factor = 0.0;

  // Weight of the photometric residual, metres per unit of intensity
  // (0.01: an intensity error of 0.1 counts as 1 mm); 0 = geometry only.
  // Needs metric point_to_plane or symmetric and projective association.
  double color_weight = 0.0;

  // Levenberg-Marquardt (point_to_plane_lm): damped steps per association
  // (>= 1) and the initial damping relative to diag(H) (> 0).
  int lm_steps_per_iteration = 5;
  double lm_initial_lambda = 1e-4;

  // A level stops early when an increment rotates less than this (radians)
  // and translates less than min_translation_step (metres); both >= 0.
  double min_rotation_step = 1e-6;
  double min_translation_step = 1e-6;
  // Eigen-directions of the 6x6 system with eigenvalue below this fraction
  // of the largest are not updated (reported as degenerate), in [0, 1).
  double degenerate_eigenvalue_ratio = 1e-9;
  // Fewer inlier pairs than this at any level fails the alignment, >= 3.
  int min_inliers = 100;

  // Threads for association and the normal equations (<= 0: all); the
  // result does not depend on it.
  int num_threads = 0;

  // The message names the key, e.g. "icp.max_distance = -1; must be > 0".
  bool Validate(std::string* error, const std::string& prefix = "icp") const;
};

// One pyramid level of a depth frame, in its camera's frame.
struct IcpLevel {
  CameraIntrinsics camera;  // pinhole camera of this level
  cv::Mat vertices;         // CV_32FC3 metres; NaN = invalid
  cv::Mat normals;          // CV_32FC3 unit, towards the camera; NaN = invalid
  // CV_32FC1 intensity in [0, 1] and its central-difference gradients (per
  // pixel, NaN on the border); all empty when the frame has no colour.
  cv::Mat intensity;
  cv::Mat gradient_x;
  cv::Mat gradient_y;
};

struct IcpFrame {
  std::vector<IcpLevel> levels;  // level 0 = input resolution
  bool has_intensity() const {
    return !levels.empty() && !levels[0].intensity.empty();
  }
};

// Builds the pyramid of a depth map (CV_32FC1 metres, 0/NaN invalid, size of
// `camera`) and optional colour (CV_8UC3 BGR of the same size, or empty):
// depth halved by block median (DownsampleDepth), vertex and normal maps per
// level (ComputeVertexMap, ComputeNormalMap), grey intensity by cv::pyrDown.
// `normals` (CV_32FC3, same size, or empty) replaces level 0's computed
// normals, e.g. the ray-cast normals of a TSDF. InvalidArgument for bad
// types, sizes, camera or num_levels < 1, or a size that does not halve.
StatusOr<IcpFrame> BuildIcpFrame(const cv::Mat& depth, const cv::Mat& color,
                                 const CameraIntrinsics& camera, int num_levels,
                                 const cv::Mat& normals = cv::Mat(),
                                 double max_normal_depth_jump = 0.1);

// An unstructured point cloud for nearest-neighbour ICP.
struct IcpPointCloud {
  std::vector<Vector3d> points;   // metres
  std::vector<Vector3d> normals;  // unit; same size as points
};

// The valid points and normals of one level.
IcpPointCloud PointCloudOf(const IcpLevel& level);

enum class IcpTermination {
  kConverged,      // the last level's increment fell below the steps
  kMaxIterations,  // the iterations ran out (the pose is still usable)
  kTooFewInliers,  // failed: fewer than min_inliers pairs
  kNoSamples,      // failed: the source has no valid point
};
const char* IcpTerminationName(IcpTermination termination);

struct IcpLevelSummary {
  int level = 0;
  int width = 0;  // image size of the level (0 for point clouds)
  int height = 0;
  int num_samples = 0;  // selected source points
  int iterations = 0;   // associations made
  int num_inliers = 0;  // pairs kept at the last association
  // RMS residual at the first / last association, metres: the point-to-
  // plane distance n_q . (T p - q) (for point_to_point without
  // point_to_point_on_surface: the point distance |T p - q|).
  double initial_rms = 0;
  double final_rms = 0;
  bool converged = false;  // stopped by the step thresholds
  // Smallest / largest eigenvalue of the last 6x6 system (0: degenerate).
  double eigenvalue_ratio = 0;
  int num_degenerate_directions = 0;  // not updated at the last step
};

struct IcpSummary {
  std::vector<IcpLevelSummary> levels;  // in the order run (coarsest first)
  int total_iterations = 0;
  // After the last update: RMS metric residual (metres) and inliers of a
  // final association at level 0.
  double final_rms = 0;
  int num_inliers = 0;
  IcpTermination termination = IcpTermination::kMaxIterations;
  std::string message;  // one line with the numbers
  double seconds = 0;

  // The pose is usable (converged or ran out of iterations).
  bool usable() const {
    return termination == IcpTermination::kConverged ||
           termination == IcpTermination::kMaxIterations;
  }
};

// Aligns `source` to `target` starting from *target_from_source, which is
// overwritten with the result (left unchanged when the alignment fails).
// InvalidArgument for invalid options, frames with different numbers of
// levels than options.num_levels, or a colour term without intensity.
StatusOr<IcpSummary> AlignFrames(const IcpFrame& source, const IcpFrame& target,
                                 const IcpOptions& options,
                                 Pose3d* target_from_source);

// The same for unstructured clouds: one level (iterations_per_level[0]),
// nearest-neighbour association whatever options.association says, no
// colour term. InvalidArgument for empty clouds or normals of the wrong size.
StatusOr<IcpSummary> AlignPointClouds(const IcpPointCloud& source,
                                      const IcpPointCloud& target,
                                      const IcpOptions& options,
                                      Pose3d* target_from_source);

// The indices (into points) that `options.sampling` selects, sorted. Points
// with a non-finite point or normal are never selected. `pixels` (same size,
// or empty) are the points' image positions for kUniform's pixel grid;
// without them kUniform takes every k-th point.
std::vector<int> SelectSamples(const std::vector<Vector3d>& points,
                               const std::vector<Vector3d>& normals,
                               const std::vector<Eigen::Vector2i>& pixels,
                               const IcpOptions& options);

// Gelfand et al.'s 6x6 constraint covariance sum_i v_i v_i^T, v_i = ((p_i -
// c) x n_i / L, n_i), over the points in `indices`: c is the centroid of all
// valid points and L their mean distance from it (so rotations and
// translations are comparable, and subsets of one cloud compare).
// Its eigenvalues say how well each motion is pinned; a near-zero one is a
// sliding direction.
Matrix6d ConstraintCovariance(const std::vector<Vector3d>& points,
                              const std::vector<Vector3d>& normals,
                              const std::vector<int>& indices);

}  // namespace bundle

#endif  // LIBBUNDLE_TRACKING_ICP_H_
