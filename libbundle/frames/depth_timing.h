// Depth/colour time offset compensation.
//
// RGB-D sensors do not take the two images at once: in TUM fr1 every depth
// image is 8-17 ms before or after its colour image (FrameInfo::timestamp
// vs depth_timestamp), while a hand-held camera moves ~0.35 m/s. Keypoints
// are found in colour and lifted with depth, and the dense cache is built
// from the depth, so without a correction a frame's geometry mixes two
// camera poses (millimetres to a centimetre of error per point).
//
// Given the camera motion over the offset, as the colour-time poses of
// neighbouring frames (constant body velocity in between), this moves a
// frame's depth-derived geometry to its colour time:
//   color_cam_from_depth_cam = Exp(Log(cam_a_from_cam_b) * dt / (t_b - t_a)),
//   dt = depth_timestamp - timestamp + offset_correction_s,
// for any two poses a, b at colour times t_a < t_b of the same motion.
//   - keypoints (pixel in colour, point lifted from depth): the lifted point
//     moved into the colour camera lies on the surface but off the
//     keypoint's ray; the new point is where the ray meets the surface's
//     tangent plane there (normal from the dense cache), or, without a
//     usable normal, the ray point at the moved point's depth;
//   - the dense cache: each colour-time pixel takes the depth camera's
//     surface along its ray (inverse warp, a few fixed-point steps with
//     bilinear inverse depth where the four neighbours agree), normals rotated;
//     intensity and gradients are colour and stay.
// A compensated frame's corrected offset is zero (depth_timestamp =
// timestamp - offset_correction_s), so applying it twice (a chunk's overlap
// frame) is a no-op. Ground truth is never used here.
#ifndef LIBBUNDLE_FRAMES_DEPTH_TIMING_H_
#define LIBBUNDLE_FRAMES_DEPTH_TIMING_H_

#include <optional>
#include <string>
#include <vector>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/dense_frame.h"
#include "libbundle/geometry/pose.h"

namespace bundle {

struct Frame;  // frame.h (which holds these options in FrameOptions)

// Config section frames.depth_timing (FrameOptions::depth_timing). Applied
// by whoever knows the camera motion: the bundler (chunk poses),
// `bundlekit match` (neighbour-frame estimate) and the fusion (final poses:
// each depth image integrated at its own time, reconstruction.h);
// PreprocessFrame ignores it.
struct DepthTimingOptions {
  // Move each frame's depth (lifted keypoints, dense cache) to the time of
  // its colour image with the estimated camera motion.
  bool compensate = true;
  // Frames whose depth is more than this from their colour image are left
  // as they are (a pairing or timestamp problem, not sensor asynchrony),
  // seconds. TUM fr1: at most 17 ms.
  double max_offset_s = 0.05;
  // Offsets below this are not worth a correction, seconds.
  double min_offset_s = 0.0005;
  // The motion is estimated only from neighbouring poses at most this far
  // apart in time, seconds (constant velocity does not hold for longer).
  double max_neighbor_dt_s = 0.25;
  // Dense cache warp: inverse depth is sampled bilinearly where the four
  // neighbours agree within this fraction of the depth, else the nearest pixel
  // is used (no blending across a discontinuity), metres per metre of depth.
  double max_depth_jump = 0.1;
  // Keypoints: the tangent-plane intersection is used only where the ray
  // meets the plane at more than this angle from grazing (cosine of the
  // angle between ray and normal); else the moved point's depth is kept.
  double min_ray_normal_cos = 0.3;
  // The stamps' error: the true depth-minus-colour offset of a frame is
  // depth_timestamp - timestamp + offset_correction_s, seconds (one value per
  // sequence; max_offset_s and min_offset_s apply to the corrected offset).
  // The bundler adds the estimate of estimate_offset to it.
  double offset_correction_s = 0.0;
  // Estimate offset_correction_s from the data (bundling/depth_offset.h): a
  // pilot over estimate_pilot_chunks chunks scores corrections on the grid
  // offset_correction_s + [-estimate_max_correction_s,
  // +estimate_max_correction_s] in steps of estimate_step_s (seconds) and
  // applies the best one where the data supports it. Only with compensate.
  // Off by default: on hand-held sequences (<= 0.5 m/s) it helps where the
  // stamps are wrong and stays out where they are right, but on the fast
  // synthetic presets (~2.4 m/s) it applied a wrong correction (regression
  // loop ATE 0.60 -> 1.54 mm), and its estimates carry an unexplained
  // -1.5 ms bias on truly late depth.
  bool estimate_offset = false;
  double estimate_max_correction_s = 0.02;
  double estimate_step_s = 0.002;
  int estimate_pilot_chunks = 6;
  // Estimates smaller than this are not applied, seconds: the estimator's
  // own bias, shared by every chunk of a sequence (so not in the chunks'
  // spread), was up to 1.4 ms on hand-held synthetic sequences.
  double estimate_min_correction_s = 0.002;

  // The message names the key relative to this struct, e.g.
  // "max_offset_s = -1; must be > 0 and finite" (frames.depth_timing.* in a
  // config).
  bool Validate(std::string* error) const;
};

// The corrected depth-minus-colour offset of `frame`, seconds:
// depth_timestamp - timestamp + options.offset_correction_s.
double CorrectedDepthOffset(const Frame& frame,
                            const DepthTimingOptions& options);

// color_cam_from_depth_cam for a camera moving at the constant body velocity
// of cam_a_from_cam_b over dt_ab_s seconds (t_b - t_a > 0), with the depth
// image depth_minus_color_s seconds after (< 0: before) the colour image.
Pose3d ColorFromDepthCamera(const Pose3d& cam_a_from_cam_b, double dt_ab_s,
                            double depth_minus_color_s);

// The same for every frame from colour-time poses (world_from_cam, one per
// frame, missing where unknown; frames in time order): the motion between
// the nearest earlier and later frames with poses (central difference), or
// between the frame and its one neighbour at a sequence end, each within
// max_neighbor_dt_s. nullopt where there is nothing to do (compensation off,
// |offset| < min_offset_s or > max_offset_s, no pose, no neighbour).
std::vector<std::optional<Pose3d>> EstimateColorFromDepth(
    const std::vector<const Frame*>& frames,
    const std::vector<std::optional<Pose3d>>& world_from_cam,
    const DepthTimingOptions& options);

// Colour and depth timestamps of one frame, seconds (FrameInfo::timestamp,
// FrameInfo::depth_timestamp): all EstimateColorFromDepth needs of a frame.
struct FrameTimestamps {
  double color_s = 0.0;
  double depth_s = 0.0;
};

// EstimateColorFromDepth above for frames given by their timestamps alone
// (e.g. the fusion, which holds the final poses but no Frame): the same
// model and rules, frames[k] usable where world_from_cam[k] is set.
std::vector<std::optional<Pose3d>> EstimateColorFromDepth(
    const std::vector<FrameTimestamps>& frames,
    const std::vector<std::optional<Pose3d>>& world_from_cam,
    const DepthTimingOptions& options);

// The point the colour-time camera sees at `pixel` (full-resolution
// undistorted camera `camera`), given the point the depth camera lifted
// there (point_in_depth_cam) and the surface normal around it in the depth
// camera (NaN/zero = unknown).
Vector3d RelocateLiftedPoint(const CameraIntrinsics& camera,
                             const Eigen::Vector2f& pixel,
                             const Vector3d& point_in_depth_cam,
                             const Vector3f& normal_in_depth_cam,
                             const Pose3d& color_from_depth,
                             const DepthTimingOptions& options);

// The dense cache seen from the colour-time camera (see the file comment).
// Pixels whose ray meets no depth are invalid (depth 0, NaN normal).
DenseFrame WarpDenseFrame(const DenseFrame& dense,
                          const Pose3d& color_from_depth,
                          const DepthTimingOptions& options);

// The points of frame.keypoints moved to the colour time
// (RelocateLiftedPoint, normals from frame.dense where it has them), one per
// keypoint.
std::vector<Vector3d> RelocatedKeypointPoints(
    const Frame& frame, const Pose3d& color_from_depth,
    const DepthTimingOptions& options);

// Keypoints and dense cache of *frame moved to its colour time; then
// frame->depth_timestamp = frame->timestamp - options.offset_correction_s
// (corrected offset zero).
void CompensateDepthTime(const Pose3d& color_from_depth,
                         const DepthTimingOptions& options, Frame* frame);

}  // namespace bundle

#endif  // LIBBUNDLE_FRAMES_DEPTH_TIMING_H_
