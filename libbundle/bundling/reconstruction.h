// Fusion of a bundled sequence: every valid frame is re-read from the reader,
// preprocessed as the front end does (undistortion, depth gating, bilateral
// filter, erosion; libbundle/frames) and integrated into a voxel-hashed TSDF
// at its final pose. The full images live only while their frame is fused.
//
// Depth/colour time offset (frames.depth_timing, depth_timing.h): the final
// poses are those of the colour images, while each depth image was taken
// FrameInfo::depth_timestamp - timestamp + offset_correction_s earlier or
// later (the caller sets the bundler's correction,
// BundlingResult::depth_timing.applied_correction_s). With
// compensation on, the motion over that offset (color_from_depth, constant
// velocity between the frame's neighbours on the final trajectory) places the
// depth at world_from_cam * color_from_depth, and the voxel colours are still
// looked up in the colour image at world_from_cam (the two-pose
// TsdfVolume::Integrate). Frames with nothing to compensate (compensation
// off, offset outside [min_offset_s, max_offset_s], no valid neighbour within
// max_neighbor_dt_s) are fused at world_from_cam as before.
#ifndef LIBBUNDLE_BUNDLING_RECONSTRUCTION_H_
#define LIBBUNDLE_BUNDLING_RECONSTRUCTION_H_

#include <optional>
#include <string>
#include <vector>

#include "libbundle/bundling/bundler.h"
#include "libbundle/frames/depth_timing.h"
#include "libbundle/frames/frame.h"
#include "libbundle/io/sequence.h"
#include "libbundle/tsdf/tsdf_volume.h"
#include "libbundle/util/status.h"

namespace bundle {

struct FusionSummary {
  int num_integrated = 0;
  int num_skipped_invalid = 0;  // frames without a valid pose
  // Integrated frames whose depth was placed at its own time (see above).
  int num_depth_time_compensated = 0;
  // Frames whose images could not be read or preprocessed (with reasons).
  std::vector<std::string> failures;
  double seconds = 0.0;
  TsdfStats stats;
};

// Where each frame's depth image is fused when it is not at the colour pose:
// world_from_depth_cam = world_from_cam * color_from_depth, color_from_depth
// from EstimateColorFromDepth with `options` over the valid frames' final
// poses (timestamps from reader.Frame(frames[i].index); frames in time
// order). nullopt where the depth is fused at world_from_cam: invalid frames
// and frames with nothing to compensate.
std::vector<std::optional<Pose3d>> WorldFromDepthCam(
    const SequenceReader& reader, const std::vector<FrameResult>& frames,
    const DepthTimingOptions& options);

// Integrates frames[i] (valid ones) of `reader` into *volume, in batches:
// a batch's frames are read, preprocessed and prepared (TsdfVolume::Prepare)
// on up to num_threads threads (<= 0: all), then fused by one
// IntegrateFrames call (the volume's threads, over blocks). Fusion keeps
// frame order voxel by voxel, so the result does not depend on num_threads.
// Per-frame read errors are recorded in summary->failures and skipped. A
// failed integration stops it with the volume's status, prefixed "fusion of
// frame N: " (the TSDF memory budget, tsdf_volume.h); an interrupt returns
// Cancelled.
// frame_options.depth_timing places each depth image (WorldFromDepthCam).
Status FuseFrames(const SequenceReader& reader,
                  const std::vector<FrameResult>& frames,
                  const FrameOptions& frame_options, int num_threads,
                  bool show_progress, TsdfVolume* volume,
                  FusionSummary* summary);

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_RECONSTRUCTION_H_
