// Ray casting of a TsdfVolume from any camera pose (Parker et al. 1998 in
// the KinectFusion form): per pixel, the first zero crossing from + to - of
// the trilinear sdf along the pixel's ray. Used for report images and tests.
//
// Unallocated blocks are skipped whole; inside allocated ones the ray steps
// by step_factor * sdf (at least half a voxel), and the crossing is refined
// by linear interpolation between the last two samples (one secant step).
#ifndef LIBBUNDLE_TSDF_RAYCAST_H_
#define LIBBUNDLE_TSDF_RAYCAST_H_

#include <string>

#include <opencv2/core/mat.hpp>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/tsdf/tsdf_volume.h"
#include "libbundle/util/status.h"

namespace bundle {

struct RaycastOptions {
  // Depth range searched along each ray, metres (along the optical axis).
  double min_depth = 0.1;
  double max_depth = 5.0;
  // Voxels below this weight (observations at 1 m) count as unobserved;
  // must be > 0.
  double min_weight = 0.5;
  // Fraction of the sampled sdf that a step advances, in (0, 1].
  double step_factor = 0.8;
  // Threads (<= 0: all); results do not depend on it.
  int num_threads = 0;

  // Keys are named "raycast.<field>".
  bool Validate(std::string* error) const;
};

struct RaycastImages {
  cv::Mat depth;    // CV_32FC1, metres along the optical axis, 0 = no hit
  cv::Mat normals;  // CV_32FC3, unit, camera frame, towards the camera; 0
  cv::Mat color;    // CV_8UC3 BGR from voxel colours; 0 where no hit
  cv::Mat shaded;   // CV_8UC3 grey Lambertian shading, light at the camera
};

// Renders the volume seen by `camera` (pinhole) at `world_from_cam`.
// InvalidArgument for invalid options or camera; Cancelled when a signal
// arrives (interrupt.h), checked per image row.
StatusOr<RaycastImages> Raycast(const TsdfVolume& volume,
                                const CameraIntrinsics& camera,
                                const Pose3d& world_from_cam,
                                const RaycastOptions& options);

}  // namespace bundle

#endif  // LIBBUNDLE_TSDF_RAYCAST_H_
