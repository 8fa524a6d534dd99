// Checks and links between two frames that the bundling stages share: the
// dense check of a relative pose, ICP on the dense caches, the points that
// tie two frames in virtual correspondences, view angles.
#ifndef LIBBUNDLE_BUNDLING_INTERNAL_FRAME_LINKS_H_
#define LIBBUNDLE_BUNDLING_INTERNAL_FRAME_LINKS_H_

#include <string>
#include <vector>

#include "libbundle/bundling/bundling_options.h"
#include "libbundle/frames/frame.h"
#include "libbundle/geometry/dense_frame.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/registration/icp.h"
#include "libbundle/util/status.h"

namespace bundle {
namespace internal {

// Dense check of `target_from_source` in both directions (FilterOptions'
// projective thresholds, the bundler's verify_* limits). False with *why
// (when not null) naming the numbers.
bool VerifyRelativePose(const DenseFrame& source, const DenseFrame& target,
                        const Pose3d& target_from_source,
                        const BundlingOptions& options, std::string* why);

// Fraction of the cache's pixels with valid depth (0 for an empty cache).
double ValidDepthFraction(const DenseFrame& dense);

// Angle between the optical axes of two world_from_cam poses, degrees.
double ViewAngleDeg(const Pose3d& a, const Pose3d& b);

// Up to `count` valid points of a dense cache, evenly spread over its valid
// pixels in scan order (camera frame, metres).
std::vector<Vector3d> DenseGridPoints(const DenseFrame& dense, int count);

// Points of `frame` that tie it rigidly to another frame in a virtual
// correspondence: its keypoints, topped up from the dense cache when it has
// fewer than `count`.
std::vector<Vector3d> LinkPoints(const Frame& frame, int count);

// The ICP pyramid of a dense cache (depth only; options.icp.num_levels).
StatusOr<IcpFrame> IcpFrameOf(const DenseFrame& dense,
                              const BundlingOptions& options);

// ICP of `source` onto `target` from *target_from_source (overwritten on
// success). False with *why when the frames cannot be aligned.
bool AlignByIcp(const IcpFrame& source, const IcpFrame& target,
                const BundlingOptions& options, Pose3d* target_from_source,
                std::string* why);

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_INTERNAL_FRAME_LINKS_H_
