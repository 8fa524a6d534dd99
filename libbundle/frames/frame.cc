#include "libbundle/frames/frame.h"
#include "libbundle/util/validation.h"

#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

#include <opencv2/imgproc.hpp>

namespace bundle {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool SameLens(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx &&
         a.fy == b.fy && a.cx == b.cx && a.cy == b.cy && a.k1 == b.k1 &&
         a.k2 == b.k2 && a.p1 == b.p1 && a.p2 == b.p2 && a.k3 == b.k3;
}

// The undistortion maps of `camera` and the mask of the undistorted pixels
// that come from inside the raw image. A sequence has one camera, so the
// last camera's maps are kept (a pure cache: computing them took ~3 ms of a
// frame's preprocessing, twice per run). The maps are shared read-only; the
// mask is a copy the caller owns.
void UndistortionMapsAndMask(const CameraIntrinsics& camera, cv::Mat* map_x,
                             cv::Mat* map_y, cv::Mat* valid_mask) {
  struct Cache {
    std::mutex mutex;
    bool filled = false;
    CameraIntrinsics camera;
    cv::Mat map_x;
    cv::Mat map_y;
    cv::Mat valid_mask;
  };
  static Cache* const cache = new Cache;  // never destroyed (style guide)
  std::lock_guard<std::mutex> lock(cache->mutex);
  if (!cache->filled || !SameLens(cache->camera, camera)) {
    cache->camera = camera;
    // Fresh buffers: callers may still read the previous maps.
    cache->map_x = cv::Mat();
    cache->map_y = cv::Mat();
    cache->valid_mask = cv::Mat();
    camera.UndistortionMaps(&cache->map_x, &cache->map_y);
    const cv::Mat ones(camera.height, camera.width, CV_8UC1, cv::Scalar(255));
    cv::remap(ones, cache->valid_mask, cache->map_x, cache->map_y,
              cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
    cache->filled = true;
  }
  *map_x = cache->map_x;
  *map_y = cache->map_y;
  *valid_mask = cache->valid_mask.clone();
}

std::string SizeString(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

}  // namespace

bool DenseCacheOptions::Validate(std::string* error) const {
  if (width < 3) return ValidationError(error, "width", width, "must be >= 3");
  if (height < 3)
    return ValidationError(error, "height", height, "must be >= 3");
  if (!(intensity_blur_sigma >= 0.0) || !std::isfinite(intensity_blur_sigma)) {
    return ValidationError(error, "intensity_blur_sigma", intensity_blur_sigma,
                           "must be >= 0 and finite");
  }
  if (!(max_normal_depth_jump > 0.0)) {
    return ValidationError(error, "max_normal_depth_jump",
                           max_normal_depth_jump, "must be > 0");
  }
  return true;
}

bool FrameOptions::Validate(std::string* error) const {
  std::string child_error;
  if (!ValidateChild(depth.Validate(&child_error), "depth.", child_error,
                     error) ||
      !ValidateChild(dense.Validate(&child_error), "dense.", child_error,
                     error) ||
      !ValidateChild(depth_timing.Validate(&child_error), "depth_timing.",
                     child_error, error)) {
    return false;
  }
  if (pyramid_levels < 1 || pyramid_levels > 8) {
    return ValidationError(error, "pyramid_levels", pyramid_levels,
                           "must be in [1, 8]");
  }
  return true;
}

StatusOr<FrameImages> PreprocessFrame(const cv::Mat& color,
                                      const cv::Mat& depth,
                                      const CameraIntrinsics& camera,
                                      const FrameOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument("frames." + error);
  if (!camera.Validate(&error)) return InvalidArgument(error);
  if (color.empty() || color.type() != CV_8UC3) {
    return DataError("colour image must be CV_8UC3 (8-bit BGR), got type " +
                     std::to_string(color.type()) + " size " +
                     SizeString(color));
  }
  if (depth.empty() || depth.type() != CV_32FC1) {
    return DataError("depth image must be CV_32FC1 metres, got type " +
                     std::to_string(depth.type()) + " size " +
                     SizeString(depth));
  }
  if (color.cols != camera.width || color.rows != camera.height ||
      depth.cols != camera.width || depth.rows != camera.height) {
    return DataError("image sizes (colour " + SizeString(color) + ", depth " +
                     SizeString(depth) + ") differ from the camera's " +
                     std::to_string(camera.width) + "x" +
                     std::to_string(camera.height));
  }
  if (options.dense.width > camera.width ||
      options.dense.height > camera.height) {
    return InvalidArgument(
        "frames.dense.width x height = " + std::to_string(options.dense.width) +
        "x" + std::to_string(options.dense.height) +
        "; must not exceed the image size " + std::to_string(camera.width) +
        "x" + std::to_string(camera.height));
  }

  FrameImages images;
  // A fresh matrix: remap into a header sharing `depth` would overwrite the
  // caller's image.
  cv::Mat raw_depth;
  if (options.undistort && camera.HasDistortion()) {
    images.camera = camera.Undistorted();
    cv::Mat map_x;
    cv::Mat map_y;
    UndistortionMapsAndMask(camera, &map_x, &map_y, &images.valid_mask);
    // Replicated borders: a black border would be a strong edge.
    cv::remap(color, images.color, map_x, map_y, cv::INTER_LINEAR,
              cv::BORDER_REPLICATE);
    if (options.depth_distorted) {
      // Nearest neighbour: interpolating depth would invent surfaces between
      // foreground and background.
      cv::remap(depth, raw_depth, map_x, map_y, cv::INTER_NEAREST,
                cv::BORDER_CONSTANT, cv::Scalar::all(0));
    } else {
      raw_depth = depth;  // already on the undistorted grid
    }
  } else {
    images.camera = camera;
    images.color = color.clone();
    raw_depth = depth;
    images.valid_mask = cv::Mat(color.size(), CV_8UC1, cv::Scalar(255));
  }
  cv::cvtColor(images.color, images.gray, cv::COLOR_BGR2GRAY);
  images.depth = FilterDepth(raw_depth, options.depth, options.num_threads);
  images.intensity_pyramid =
      BuildPyramid(images.gray, options.pyramid_levels, /*is_depth=*/false);
  images.depth_pyramid =
      BuildPyramid(images.depth, options.pyramid_levels, /*is_depth=*/true);
  return images;
}

DenseFrame BuildDenseFrame(const FrameImages& images,
                           const DenseCacheOptions& options) {
  const int width = options.width;
  const int height = options.height;
  DenseFrame dense;
  dense.width = width;
  dense.height = height;
  dense.camera = images.camera.Scaled(width, height).Undistorted();

  const cv::Mat depth = DownsampleDepth(images.depth, width, height);
  const cv::Mat normals = ComputeNormalMap(
      ComputeVertexMap(depth, dense.camera), options.max_normal_depth_jump);

  cv::Mat gray_f;
  images.gray.convertTo(gray_f, CV_32F, 1.0 / 255.0);
  if (options.intensity_blur_sigma > 0.0) {
    cv::GaussianBlur(gray_f, gray_f, cv::Size(0, 0),
                     options.intensity_blur_sigma);
  }
  cv::Mat intensity;
  cv::resize(gray_f, intensity, cv::Size(width, height), 0, 0, cv::INTER_AREA);

  const size_t n = static_cast<size_t>(width) * height;
  dense.depth.resize(n);
  dense.normals.resize(n);
  dense.intensity.resize(n);
  dense.gradient_u.assign(n, kNaN);
  dense.gradient_v.assign(n, kNaN);
  for (int v = 0; v < height; ++v) {
    const float* d_row = depth.ptr<float>(v);
    const cv::Vec3f* n_row = normals.ptr<cv::Vec3f>(v);
    const float* i_row = intensity.ptr<float>(v);
    for (int u = 0; u < width; ++u) {
      const size_t index = dense.Index(u, v);
      dense.depth[index] = d_row[u];
      dense.normals[index] = Vector3f(n_row[u][0], n_row[u][1], n_row[u][2]);
      dense.intensity[index] = i_row[u];
    }
  }
  for (int v = 1; v + 1 < height; ++v) {
    for (int u = 1; u + 1 < width; ++u) {
      const size_t index = dense.Index(u, v);
      dense.gradient_u[index] =
          0.5f * (dense.intensity[index + 1] - dense.intensity[index - 1]);
      dense.gradient_v[index] = 0.5f * (dense.intensity[index + width] -
                                        dense.intensity[index - width]);
    }
  }
  return dense;
}

StatusOr<DenseFrame> BuildDenseFrameAt(const cv::Mat& color,
                                       const cv::Mat& depth,
                                       const CameraIntrinsics& camera,
                                       const FrameOptions& options, int width,
                                       int height) {
  FrameOptions at = options;
  at.pyramid_levels = 1;
  at.num_threads = 1;
  at.dense.width = width;
  at.dense.height = height;
  StatusOr<FrameImages> images = PreprocessFrame(color, depth, camera, at);
  if (!images.ok()) return images.status();
  return BuildDenseFrame(*images, at.dense);
}

}  // namespace bundle
