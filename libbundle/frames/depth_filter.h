// Per-pixel depth processing of one frame: range gating, bilateral filter,
// erosion at depth discontinuities, vertex and normal maps, pyramids and the
// block downsampling of the dense cache.
//
// Depth policy (DESIGN.md, one policy for the whole project, see also
// libbundle/geometry/dense_frame.h): depth images are CV_32FC1 metres along
// the optical axis; 0 means invalid. Every function here reads NaN as invalid
// too and writes 0 for invalid pixels. Vertex and normal maps are CV_32FC3
// in the camera frame; invalid entries are NaN.
#ifndef LIBBUNDLE_FRAMES_DEPTH_FILTER_H_
#define LIBBUNDLE_FRAMES_DEPTH_FILTER_H_

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "libbundle/geometry/camera.h"

namespace bundle {

struct DepthFilterOptions {
  // Readings outside [min_depth, max_depth] are invalid, metres
  // (BundleFusion s_sensorDepthMin / s_sensorDepthMax).
  double min_depth = 0.1;
  double max_depth = 4.0;
  // Edge-preserving bilateral smoothing of the depth (BundleFusion
  // s_depthFilter, s_depthSigmaD, s_depthSigmaR). Invalid pixels neither
  // receive nor give weight.
  bool bilateral = true;
  double bilateral_sigma_space = 5.0;  // pixels
  double bilateral_sigma_depth = 0.1;  // metres
  // Half-width of the bilateral window, pixels. BundleFusion's GPU kernel
  // uses 2 * sigma_space (10); 5 keeps the CPU cost at a quarter.
  int bilateral_radius = 5;
  // Erosion at discontinuities (BundleFusion erodeDepthMap): a pixel is
  // invalidated when more than `erosion_max_fraction` of the pixels (inside the
  // image) within `erosion_radius` are invalid or differ from it by more than
  // `erosion_depth_threshold` metres. Radius 0 disables the erosion.
  int erosion_radius = 3;                 // pixels
  double erosion_depth_threshold = 0.05;  // metres
  double erosion_max_fraction = 0.3;      // of the window, in [0, 1]

  // The message names the key relative to this struct, e.g.
  // "min_depth = -1; must be >= 0 and finite" (frames.depth.min_depth or
  // tracking.depth.min_depth once the owner adds its prefix).
  bool Validate(std::string* error) const;
};

// Whether a depth value is valid under the policy above.
inline bool IsValidDepth(float d) { return d > 0.0f && d < 1e30f; }

// Copies `depth` (CV_32FC1) with readings outside [min_depth, max_depth]
// and NaN set to 0.
cv::Mat GateDepth(const cv::Mat& depth, double min_depth, double max_depth);

// Bilateral filter over valid pixels only (see DepthFilterOptions). Runs on
// up to num_threads threads (<= 0: all); the result does not depend on it.
cv::Mat BilateralFilterDepth(const cv::Mat& depth, double sigma_space,
                             double sigma_depth, int radius, int num_threads);

// Erosion at discontinuities (see DepthFilterOptions).
cv::Mat ErodeDepthDiscontinuities(const cv::Mat& depth, int radius,
                                  double depth_threshold, double max_fraction,
                                  int num_threads);

// Gate, bilateral filter and erosion in that order, as configured.
cv::Mat FilterDepth(const cv::Mat& depth, const DepthFilterOptions& options,
                    int num_threads);

// Back-projects every valid pixel with the pinhole `camera` (the depth
// image's size must equal the camera's). CV_32FC3, NaN where invalid.
cv::Mat ComputeVertexMap(const cv::Mat& depth, const CameraIntrinsics& camera);

// Normals from central differences of the vertex map, unit length, pointing
// towards the camera. NaN where a neighbour is invalid or the neighbours
// differ in depth by more than max_depth_jump_per_metre * depth (a
// discontinuity, not a surface).
cv::Mat ComputeNormalMap(const cv::Mat& vertex_map,
                         double max_depth_jump_per_metre = 0.1);

// Downsamples depth to width x height: every output pixel takes the median
// of the valid depths of its source block, or 0 when fewer than half of the
// block is valid. The median keeps edges sharp instead of averaging across
// a discontinuity.
cv::Mat DownsampleDepth(const cv::Mat& depth, int width, int height);

// Image pyramid by repeated halving: level 0 is `image`; intensity images
// (any type cv::pyrDown takes) use cv::pyrDown, depth (CV_32FC1 with
// is_depth) uses DownsampleDepth so invalid pixels never blend in.
std::vector<cv::Mat> BuildPyramid(const cv::Mat& image, int num_levels,
                                  bool is_depth);

}  // namespace bundle

#endif  // LIBBUNDLE_FRAMES_DEPTH_FILTER_H_
