// Frames: what the front end keeps of an RGB-D image pair, and the one-shot
// preprocessing that produces it.
//
// PreprocessFrame() turns a raw colour + depth pair into FrameImages: the
// undistorted full-resolution images (when the camera has distortion the
// colour image, and the depth when FrameOptions::depth_distorted says it is
// on the distorted grid, are resampled once and everything afterwards uses
// camera.Undistorted()), a range-gated, bilateral-filtered and eroded depth
// map, and the grey image the keypoint detector reads. FrameImages is
// short-lived: the feature extractor (libbundle/features) reads it, then
// only a Frame is kept — keypoints, descriptors and the downsampled dense
// cache (DenseFrame, 80x60 by default), never the full images (DESIGN.md:
// a run never holds every full-resolution image in memory).
#ifndef LIBBUNDLE_FRAMES_FRAME_H_
#define LIBBUNDLE_FRAMES_FRAME_H_

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "libbundle/frames/depth_filter.h"
#include "libbundle/frames/depth_timing.h"
#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/dense_frame.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/util/status.h"

namespace bundle {

// The downsampled dense cache (BundleFusion's CUDACache).
struct DenseCacheOptions {
  // Size of the cache images, pixels: 80x60 (BundleFusion default) or
  // 160x120; any size up to the input resolution is accepted.
  int width = 80;
  int height = 60;
  // Gaussian blur of the intensity before downsampling, in pixels of the
  // full-resolution image (suppresses aliasing in the gradients). 0 = none.
  double intensity_blur_sigma = 2.0;
  // Normals are invalid where a neighbour differs in depth by more than
  // this fraction of the depth (a discontinuity at this resolution).
  double max_normal_depth_jump = 0.1;  // metres per metre of depth

  // The message names the key relative to this struct, e.g.
  // "width = 0; must be >= 3" (frames.dense.width in a config).
  bool Validate(std::string* error) const;
};

struct FrameOptions {
  // Resample images with distortion into their pinhole camera first.
  bool undistort = true;
  // Which pixel grid the depth image is on when the camera has distortion:
  // true = the raw (distorted) colour image's, pixel for pixel (depth
  // registered to the colour sensor by the driver: TUM, OpenNI, .sens), so
  // it is resampled with the colour; false = the undistorted pinhole
  // camera's (camera.Undistorted(); the synthetic sequences render depth so),
  // so it is used as is. Without distortion it does not matter.
  bool depth_distorted = true;
  DepthFilterOptions depth;
  DenseCacheOptions dense;
  // Levels of FrameImages::intensity_pyramid / depth_pyramid (level 0 = full
  // resolution); 1 builds no extra level.
  int pyramid_levels = 3;
  // Depth/colour time offset compensation (depth_timing.h); used by the
  // bundler and `bundlekit match`, not by PreprocessFrame.
  DepthTimingOptions depth_timing;
  // Threads for the per-pixel loops (<= 0: all). Results do not depend on it.
  int num_threads = 0;

  // Checks every field and the children's; the message names the key
  // relative to this struct, e.g. "dense.width = 0; must be >= 3" (the owner,
  // e.g. FrontEndOptions, puts "frames." in front: ValidateChild).
  bool Validate(std::string* error) const;
};

// A keypoint of the undistorted full-resolution image, lifted to 3-D.
struct Keypoint {
  Eigen::Vector2f pixel;  // pixels, undistorted image, centre of (0,0) = 0
  float size = 0.0f;      // detector's diameter, pixels (cv::KeyPoint::size)
  float angle = 0.0f;     // orientation, degrees
  float response = 0.0f;  // detector response
  int octave = 0;         // detector's packed octave (cv::KeyPoint::octave)
  Vector3d point_in_cam;  // metres, from the filtered depth at `pixel`
};

// What is kept of one frame for the rest of the run.
struct Frame {
  int id = -1;             // index of the frame in its sequence
  double timestamp = 0.0;  // seconds, of the colour image
  // Seconds, of the depth image the keypoints' points and the dense cache
  // come from; == timestamp once they are moved to the colour time
  // (depth_timing.h).
  double depth_timestamp = 0.0;
  // Pinhole camera of the undistorted full-resolution image.
  CameraIntrinsics camera;
  // Ground truth when the sequence has it (for tests and evaluation only).
  std::optional<Pose3d> world_from_cam_gt;
  // Keypoints with valid depth and their descriptors (one row each:
  // CV_32F x 128 for SIFT, CV_8U x 32 for ORB); filled by libbundle/features.
  std::vector<Keypoint> keypoints;
  cv::Mat descriptors;
  // The downsampled dense cache (depth, normals, intensity, gradients).
  DenseFrame dense;
};

// The full-resolution intermediate images of one frame (not kept).
struct FrameImages {
  CameraIntrinsics camera;  // pinhole camera of these images
  cv::Mat color;            // CV_8UC3 BGR, undistorted
  cv::Mat gray;             // CV_8UC1, undistorted
  cv::Mat depth;            // CV_32FC1 metres, 0 = invalid; filtered
  // CV_8UC1, 255 where the undistorted pixels come from inside the raw
  // image, 0 in the border that undistortion pulls in (all 255 without
  // distortion). Detectors take it (eroded) as their mask, so the edge of
  // the resampled image never yields keypoints.
  cv::Mat valid_mask;
  std::vector<cv::Mat> intensity_pyramid;  // CV_8UC1, level 0 = gray
  std::vector<cv::Mat> depth_pyramid;      // CV_32FC1, level 0 = depth
};

// Preprocesses a colour (CV_8UC3 BGR) and depth (CV_32FC1 metres, 0 or NaN
// invalid) pair of the same size as `camera`. DataError when the types or
// sizes do not match, InvalidArgument for bad options or camera.
StatusOr<FrameImages> PreprocessFrame(const cv::Mat& color,
                                      const cv::Mat& depth,
                                      const CameraIntrinsics& camera,
                                      const FrameOptions& options);

// The dense cache of preprocessed images: depth by block median of the
// filtered depth, normals from it, intensity in [0, 1] by area averaging of
// the (blurred) grey image, and central-difference gradients (NaN on the
// border). `camera` is images.camera scaled to the cache size.
DenseFrame BuildDenseFrame(const FrameImages& images,
                           const DenseCacheOptions& options);

// The dense cache of a colour/depth pair (as PreprocessFrame takes them) at
// width x height, the other cache options from options.dense: what the
// front end would have cached at that size. Without pyramids (one
// preprocessing, single-threaded). PreprocessFrame's errors.
StatusOr<DenseFrame> BuildDenseFrameAt(const cv::Mat& color,
                                       const cv::Mat& depth,
                                       const CameraIntrinsics& camera,
                                       const FrameOptions& options, int width,
                                       int height);

}  // namespace bundle

#endif  // LIBBUNDLE_FRAMES_FRAME_H_
