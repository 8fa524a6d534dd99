// Selection of the source points that take part in an alignment, once per
// pyramid level (IcpSampling in icp_options.h: all, a pixel grid, random,
// normal-space of Rusinkiewicz & Levoy 2001, stable of Gelfand et al. 2003),
// and Gelfand's constraint covariance that says how well a selection pins
// the six degrees of freedom.
#ifndef LIBBUNDLE_REGISTRATION_SAMPLING_H_
#define LIBBUNDLE_REGISTRATION_SAMPLING_H_

#include <limits>
#include <vector>

#include "libbundle/geometry/eigen_types.h"
#include "libbundle/registration/icp_frame.h"
#include "libbundle/registration/icp_options.h"

namespace bundle {

// A selected source point, in the source camera's frame.
struct IcpSample {
  Vector3d point;
  Vector3d normal;
  double intensity = std::numeric_limits<double>::quiet_NaN();  // NaN: none
};

// The indices (into points) that `options.sampling` selects, sorted. Points
// with a non-finite point or normal are never selected. `pixels` (same size,
// or empty) are the points' image positions for kUniform's pixel grid;
// without them kUniform takes every k-th point.
std::vector<int> SelectSamples(const std::vector<Vector3d>& points,
                               const std::vector<Vector3d>& normals,
                               const std::vector<Eigen::Vector2i>& pixels,
                               const IcpOptions& options);

// The samples `options.sampling` selects from a level's valid pixels, in
// pixel order; with_intensity: each carries the level's intensity (NaN when
// the level has none).
std::vector<IcpSample> SampleLevel(const IcpLevel& level,
                                   const IcpOptions& options,
                                   bool with_intensity);

// The same for a point cloud (no pixel grid: kUniform takes every k-th
// point), without intensity.
std::vector<IcpSample> SampleCloud(const IcpPointCloud& cloud,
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

#endif  // LIBBUNDLE_REGISTRATION_SAMPLING_H_
