// Dense camera tracking over a sequence: KinectFusion's loop (Newcombe et
// al., "KinectFusion: Real-time dense surface mapping and tracking", ISMAR
// 2011) on the CPU.
//
// Per frame: filter the depth (libbundle/frames), build its pyramid, align it
// by ICP (libbundle/registration/icp.h) to the reference at the previous pose,
// then
//   frame_to_frame  the reference is the previous frame;
//   frame_to_model  the reference is the TSDF ray-cast at the previous pose
//                   (depth, normals, colour), and the frame is integrated
//                   into the TSDF at its new pose.
// The first frame sets the world frame (world_from_cam = initial pose). A
// frame whose alignment fails, or moves more than max_translation /
// max_rotation_deg from the previous one, is reported lost: it gets no pose,
// is not integrated, and the next frame is tracked against the last good
// reference at the last good pose.
#ifndef LIBBUNDLE_TRACKING_TRACKER_H_
#define LIBBUNDLE_TRACKING_TRACKER_H_

#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

#include "libbundle/frames/depth_filter.h"
#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/registration/icp.h"
#include "libbundle/tsdf/raycast.h"
#include "libbundle/tsdf/tsdf_volume.h"
#include "libbundle/util/enum_names.h"
#include "libbundle/util/status.h"

namespace bundle {

enum class TrackingMode { kFrameToFrame, kFrameToModel };

inline constexpr EnumName<TrackingMode> kTrackingModeNames[] = {
    {TrackingMode::kFrameToFrame, "frame_to_frame"},
    {TrackingMode::kFrameToModel, "frame_to_model"}};
// "frame_to_frame", "frame_to_model".
const char* TrackingModeName(TrackingMode mode);
bool TrackingModeFromString(const std::string& name, TrackingMode* mode);

struct TrackerOptions {
  TrackingMode mode = TrackingMode::kFrameToModel;
  // Depth filtering before tracking (the TSDF integrates the gated raw
  // depth, as KinectFusion does).
  DepthFilterOptions depth;
  IcpOptions icp;
  TsdfOptions tsdf;
  // Ray casting of the model. min_weight 0.1 (not RaycastOptions' 0.5): with
  // the default 1/z^2 weighting one observation at up to 3 m counts, so the
  // model is usable from the second frame on.
  RaycastOptions raycast = [] {
    RaycastOptions options;
    options.min_weight = 0.1;
    return options;
  }();
  // Tracking runs on the input halved this many times (0 = input size), so
  // 640x480 input with 1 tracks at 320x240; the TSDF integrates full images.
  int downsample_levels = 0;
  // Predict the next pose by repeating the last relative motion (constant
  // velocity) instead of starting ICP from the previous pose.
  bool constant_velocity = false;
  // A frame moving more than this from the previous pose is lost (metres,
  // degrees; > 0).
  double max_translation = 0.3;
  double max_rotation_deg = 30.0;
  // After this many lost frames in a row the run should stop: the camera has
  // moved too far from the last good pose to find it again (TrackedFrame::
  // stop is set); >= 0, 0 = never stop.
  int max_consecutive_lost = 30;

  // Checks the children too; keys "tracking.<field>", "tracking.icp.<field>",
  // "tsdf.<field>", "tracking.raycast.<field>", "tracking.depth.<field>".
  bool Validate(std::string* error) const;
};

// What happened to one frame.
struct TrackedFrame {
  bool valid = false;     // the frame has a pose
  Pose3d world_from_cam;  // when valid
  IcpSummary icp;         // empty for the first frame
  bool first = false;     // the frame that set the world frame
  std::string message;    // why the frame was lost, when it was
  // Lost frames in a row up to and including this one (0 when valid).
  int consecutive_lost = 0;
  // consecutive_lost reached options.max_consecutive_lost: the caller should
  // stop (message says so).
  bool stop = false;
  double seconds = 0;  // total time of Track()
  double icp_seconds = 0;
  double raycast_seconds = 0;
  double integrate_seconds = 0;
};

class Tracker {
 public:
  // CHECK-fails on invalid options or camera (validate them first). camera:
  // the pinhole camera of the images passed to Track.
  Tracker(const TrackerOptions& options, const CameraIntrinsics& camera,
          const Pose3d& world_from_first_cam = Pose3d::Identity());

  // Tracks the next frame: depth CV_32FC1 metres (0/NaN invalid) and colour
  // CV_8UC3 BGR (or empty) of the camera's size. InvalidArgument on wrong
  // types or sizes; a frame that cannot be tracked is a TrackedFrame with
  // valid = false, not an error.
  StatusOr<TrackedFrame> Track(const cv::Mat& depth, const cv::Mat& color);

  // The TSDF (frame_to_model; empty otherwise).
  const TsdfVolume& volume() const { return volume_; }
  int num_frames() const { return num_frames_; }

 private:
  TrackerOptions options_;
  CameraIntrinsics camera_;        // input images
  CameraIntrinsics track_camera_;  // after downsampling
  TsdfVolume volume_;
  Pose3d world_from_initial_;
  bool has_reference_ = false;
  Pose3d world_from_reference_;  // pose of the last good frame
  Pose3d last_motion_;           // reference_from_previous reference
  IcpFrame reference_;           // frame_to_frame: the last good frame
  int num_frames_ = 0;
  int consecutive_lost_ = 0;
};

}  // namespace bundle

#endif  // LIBBUNDLE_TRACKING_TRACKER_H_
