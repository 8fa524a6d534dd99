// BundleFusion's correspondence filters for one frame pair, in its order
// (Dai et al. 2017, sec. 4.1 "Correspondence filtering"):
//
//   raw matches (libbundle/features)
//     1. Kabsch filter: RANSAC over 3-point minimal sets (seeded, adaptive
//        iteration count) for the rigid cam_i_from_cam_j with most inliers,
//        then Kabsch refits that drop the worst match until the largest
//        residual is below kabsch_max_residual;
//     2. degenerate sets: fewer than min_num_matches, or covariance
//        eigenvalue ratio (largest / middle) above max_condition_ratio in
//        either frame (collinear or clustered points);
//     3. surface area: the matched keypoints span less than min_surface_area
//        (area of their bounding rectangle in the principal plane) in both
//        frames;
//     4. dense verification on the dense caches with the Kabsch transform:
//        projective correspondences checked for distance, normal and
//        intensity; rejected if too few are consistent or their RMS distance
//        is too large, or if too many transformed points would lie in front
//        of the surface the other camera saw (free space seen through: the
//        transform contradicts what the other camera observed).
//
// Each stage records how many correspondences survive it, and a rejected
// pair says at which stage and why (with the numbers).
#ifndef LIBBUNDLE_CORRESPONDENCES_CORRESPONDENCE_FILTER_H_
#define LIBBUNDLE_CORRESPONDENCES_CORRESPONDENCE_FILTER_H_

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "libbundle/features/feature_matcher.h"
#include "libbundle/frames/frame.h"
#include "libbundle/geometry/dense_frame.h"
#include "libbundle/geometry/pose.h"

namespace bundle {

struct FilterOptions {
  // --- 1. Kabsch / RANSAC
  // Largest residual |cam_i_from_cam_j * p_j - p_i| an accepted set may
  // have, metres (BundleFusion s_maxKabschResidual2 = 0.02^2).
  double kabsch_max_residual = 0.02;
  // RANSAC stops when a set without outliers was drawn with this
  // probability (adaptive count), or after ransac_max_iterations.
  double ransac_confidence = 0.999;
  int ransac_max_iterations = 1000;
  // Seed of the pair's random generator; mixed with the two frame ids so
  // every pair has its own, reproducible stream.
  uint64_t ransac_seed = 0;
  // --- 2. degenerate sets
  int min_num_matches = 5;  // BundleFusion s_minNumMatchesLocal/Global
  // Largest / middle eigenvalue of the point covariance in either frame
  // above this is degenerate (BundleFusion's eigenvalue ratio, 100).
  double max_condition_ratio = 100.0;
  // --- 3. surface area
  // Metres^2 (BundleFusion s_surfAreaPcaThresh).
  double min_surface_area = 0.032;
  // --- 4. dense verification
  bool dense_verification = true;
  // Projective correspondence checks (BundleFusion s_projCorrDistThres,
  // s_projCorrNormalThres, s_projCorrColorThresh).
  double dense_max_distance = 0.15;    // metres
  double dense_min_normal_dot = 0.97;  // cosine of the normal angle
  double dense_max_color_diff = 0.1;   // intensity, [0, 1] scale
  // Reject when the RMS distance of the consistent correspondences exceeds
  // this (metres; BundleFusion s_verifySiftErrThresh), or when fewer than
  // dense_min_valid_fraction of the valid source pixels have one
  // (s_verifySiftCorrThresh). Checked in both directions.
  double dense_max_error = 0.075;
  double dense_min_valid_fraction = 0.02;
  // Visibility check (beyond BundleFusion): of the source pixels that
  // project into the target image onto valid depth, reject when more than
  // this fraction land in front of the observed target surface by more than
  // dense_max_distance (the target camera would have seen them). A wrong
  // transform between two views of a self-similar scene (repeating texture,
  // a symmetric room) puts surfaces where the other view saw free space;
  // a right one only at occlusion edges and in noise. Checked in both
  // directions; 1 disables it.
  double dense_max_free_space_fraction = 0.1;

  // The message names the key relative to this struct, e.g.
  // "kabsch_max_residual = -1; must be > 0" (filters.* in a config).
  bool Validate(std::string* error) const;
};

// An accepted correspondence between keypoint_i of frame i and keypoint_j
// of frame j.
struct Correspondence {
  int keypoint_i = -1;
  int keypoint_j = -1;
  Vector3d point_in_cam_i;  // metres
  Vector3d point_in_cam_j;
  float descriptor_distance = 0.0f;
};

enum class FilterStage {
  kAccepted,     // passed every stage
  kMatching,     // fewer than min_num_matches raw matches
  kKabsch,       // no consistent rigid set
  kDegenerate,   // too few, collinear or ill-conditioned
  kSurfaceArea,  // spans too small an area
  kDenseVerify,  // dense caches disagree with the transform
};
const char* FilterStageName(FilterStage stage);

// Correspondences left after each stage.
struct FilterCounts {
  int raw = 0;
  int kabsch = 0;
  int degenerate = 0;
  int surface_area = 0;
  int dense_verify = 0;  // = accepted
};

// Dense verification statistics of one direction or of the pair.
struct DenseVerification {
  int num_valid = 0;       // valid source pixels
  int num_consistent = 0;  // passing distance, normal and colour
  // Valid source pixels that project into the target onto valid depth, and
  // of those the ones more than dense_max_distance in front of it.
  int num_projected = 0;
  int num_free_space = 0;
  double valid_fraction = 0.0;
  double free_space_fraction = 0.0;  // num_free_space / num_projected
  double rms_distance = 0.0;         // metres, over the consistent ones
};

struct PairCorrespondences {
  int frame_i = -1;
  int frame_j = -1;
  bool accepted = false;
  FilterStage stage = FilterStage::kMatching;  // kAccepted or where rejected
  std::string reason;                          // with numbers; "" if accepted
  FilterCounts counts;
  // Raw matches and, parallel to them, whether each ended accepted.
  std::vector<FeatureMatch> raw_matches;
  std::vector<bool> raw_accepted;
  // The surviving set (empty when rejected).
  std::vector<Correspondence> correspondences;
  // Kabsch estimate on the final set (also filled for pairs rejected after
  // the Kabsch stage, for diagnostics).
  Pose3d cam_i_from_cam_j;
  double max_residual = 0.0;  // metres, of the final Kabsch set
  int ransac_iterations = 0;
  double condition_i = 0.0;
  double condition_j = 0.0;
  double surface_area_i = 0.0;  // metres^2
  double surface_area_j = 0.0;
  // Worse of the two directions: valid fraction, RMS distance and free-space
  // fraction each from the direction where it is worse.
  DenseVerification dense;
  // Median Sampson distance of the accepted set under cam_i_from_cam_j,
  // pixels (MedianSampsonDistance; NaN when rejected or undefined): how well
  // the pose, fitted to depth, explains the keypoints' pixels alone.
  double epipolar_error = std::numeric_limits<double>::quiet_NaN();
};

// Robust rigid fit: cam_i_from_cam_j with points_i ~ T * points_j. Returns
// the indices of the surviving matches (sorted) with max residual <
// max_residual, or an empty set. Deterministic for a given seed.
std::vector<int> KabschRansac(const std::vector<Vector3d>& points_i,
                              const std::vector<Vector3d>& points_j,
                              const FilterOptions& options, uint64_t seed,
                              Pose3d* cam_i_from_cam_j, double* max_residual,
                              int* iterations);

// Largest / middle eigenvalue of the covariance of `points` (infinite for
// fewer than 3 points or collinear points).
double ConditionRatio(const std::vector<Vector3d>& points);

// Area of the bounding rectangle of `points` projected onto the plane of
// their two principal axes, metres^2.
double PrincipalPlaneArea(const std::vector<Vector3d>& points);

// Projects every valid pixel of `source` into `target` with
// target_from_source and counts consistent projective correspondences.
DenseVerification VerifyDense(const DenseFrame& source,
                              const DenseFrame& target,
                              const Pose3d& target_from_source,
                              const FilterOptions& options);

// Median over `correspondences` of the Sampson distance of their keypoints'
// pixels under cam_i_from_cam_j (libbundle/geometry/epipolar.h), pixels of
// frame_i.camera (both frames from the same camera). A depth-free check of
// a relative pose: a Kabsch estimate and a reference pose can be compared on
// the images. NaN for an empty set or a pose without translation.
double MedianSampsonDistance(const Frame& frame_i, const Frame& frame_j,
                             const std::vector<Correspondence>& correspondences,
                             const Pose3d& cam_i_from_cam_j);

// Runs all stages on raw matches of frame_i (queries) against frame_j.
PairCorrespondences FilterMatches(const Frame& frame_i, const Frame& frame_j,
                                  const std::vector<FeatureMatch>& raw_matches,
                                  const FilterOptions& options);

}  // namespace bundle

#endif  // LIBBUNDLE_CORRESPONDENCES_CORRESPONDENCE_FILTER_H_
