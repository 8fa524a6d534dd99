// The choices of dense rigid alignment (libbundle/registration/icp.h), each
// step of Rusinkiewicz & Levoy's taxonomy ("Efficient variants of the ICP
// algorithm", 3DIM 2001) a config value: which source points take part
// (sampling.h), how they find partners (association.h), which pairs are
// rejected, and the metric minimised over the pose (internal/icp_objective.h).
//
// Config keys map one to one to the fields (tracking.icp.<field>,
// bundling.icp.<field>); one name table per enum.
#ifndef LIBBUNDLE_REGISTRATION_ICP_OPTIONS_H_
#define LIBBUNDLE_REGISTRATION_ICP_OPTIONS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "libbundle/util/enum_names.h"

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

// The energies are written out in icp.h.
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

  // The message names the key relative to this struct, e.g.
  // "max_distance = -1; must be > 0"; the owner puts its prefix in front
  // (ValidateChild: "tracking.icp.", "bundling.icp.").
  bool Validate(std::string* error) const;
};

}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_ICP_OPTIONS_H_
