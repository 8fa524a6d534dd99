#include "libbundle/frames/depth_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>

#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include "libbundle/util/parallel_for.h"
#include "libbundle/util/validation.h"

namespace bundle {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The per-pixel loops below are written to vectorise across a row (no
// branches, no table look-ups). On x86-64 with GCC each gets an AVX-512 and
// an AVX2 clone besides the baseline SSE2 one, picked at load time. Every
// clone does the same IEEE operations per pixel in the same order (the file
// is compiled with -ffp-contract=off: no fused multiply-adds), so the output
// does not depend on the CPU.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define BUNDLE_VECTOR_CLONES \
  __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define BUNDLE_VECTOR_CLONES
#endif

// exp(x) for x in [-20, 0] (relative error < 8e-5): 2^(x log2 e) split into
// 2^n, put into the exponent bits, times a cubic for 2^f on [0, 1).
inline float ExpNonPositive(float x) {
  const float t = x * 1.44269504f;
  const int n = static_cast<int>(t + 64.0f) - 64;  // floor(t) for t > -64
  const float f = t - static_cast<float>(n);
  float p = 7.8024521e-2f;
  p = p * f + 2.2606716e-1f;
  p = p * f + 6.9583356e-1f;
  p = p * f + 9.9992520e-1f;
  int32_t bits = (n + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof(scale));
  return p * scale;
}

// One output row of the bilateral filter. `window_top` points at the padded
// row `radius` above the output row (padded by `radius` sentinel pixels on
// every side); `sum` and `weight_sum` are scratch of `width` floats. Taps
// are visited in row-major order for every pixel, as a per-pixel loop would.
BUNDLE_VECTOR_CLONES
void BilateralRow(const float* window_top, size_t stride, int width, int radius,
                  const float* spatial, float max_diff,
                  float neg_inv_two_sigma2, float* __restrict sum,
                  float* __restrict weight_sum, float* __restrict out_row) {
  const int taps = 2 * radius + 1;
  const float* __restrict center = window_top + radius * stride + radius;
  for (int u = 0; u < width; ++u) {
    sum[u] = 0.0f;
    weight_sum[u] = 0.0f;
  }
  for (int dy = 0; dy < taps; ++dy) {
    for (int dx = 0; dx < taps; ++dx) {
      const float* __restrict row = window_top + dy * stride + dx;
      const float spatial_weight = spatial[dy * taps + dx];
      for (int u = 0; u < width; ++u) {
        const float d = row[u];
        const float diff = d - center[u];
        // Taps 4 sigma or more away (the sentinel of invalid pixels too)
        // get weight 0; the clamp keeps their exponent in range.
        const float x = diff * diff * neg_inv_two_sigma2;
        const float e = ExpNonPositive(x > -20.0f ? x : -20.0f);
        const float w = (std::abs(diff) < max_diff ? spatial_weight : 0.0f) * e;
        sum[u] += w * d;
        weight_sum[u] += w;
      }
    }
  }
  for (int u = 0; u < width; ++u) {
    // The centre tap always counts for a valid pixel: weight_sum > 0.
    out_row[u] = IsValidDepth(center[u]) ? sum[u] / weight_sum[u] : 0.0f;
  }
}

// A copy of `depth` with invalid pixels replaced by `sentinel`, and
// `border` columns of `sentinel` left and right of every row and
// `border_rows` rows of it above and below. Row r of the copy starts at
// r * (depth.cols + 2 * border). Every element is written once (no zeroing
// pass).
BUNDLE_VECTOR_CLONES
void PadRow(const float* __restrict in, int width, int border, float sentinel,
            float* __restrict out) {
  for (int u = 0; u < border; ++u) out[u] = sentinel;
  for (int u = 0; u < width; ++u) {
    const float d = in[u];
    // IsValidDepth without the branch: vectorises.
    out[border + u] = ((d > 0.0f) & (d < 1e30f)) ? d : sentinel;
  }
  for (int u = border + width; u < width + 2 * border; ++u) out[u] = sentinel;
}

std::unique_ptr<float[]> PaddedDepth(const cv::Mat& depth, int border,
                                     int border_rows, float sentinel) {
  const size_t padded_width = depth.cols + 2 * border;
  const int rows = depth.rows + 2 * border_rows;
  std::unique_ptr<float[]> padded(new float[rows * padded_width]);
  for (int r = 0; r < rows; ++r) {
    float* p = padded.get() + r * padded_width;
    const int v = r - border_rows;
    if (v < 0 || v >= depth.rows) {
      std::fill(p, p + padded_width, sentinel);
    } else {
      PadRow(depth.ptr<float>(v), depth.cols, border, sentinel, p);
    }
  }
  return padded;
}

// Erosion keeps a pixel when at most max_fraction * total taps are bad: the
// largest such count.
int32_t MaxBadTaps(double max_fraction, int total) {
  return static_cast<int32_t>(std::floor(max_fraction * total));
}

// Erosion: adds to bad[u] the taps of padded row `row` within `radius`
// columns of pixel u that differ from center[u] by more than `threshold`
// (the sentinel always does).
BUNDLE_VECTOR_CLONES
void CountFarTaps(const float* row, const float* __restrict center, int width,
                  int radius, float threshold, int32_t* __restrict bad) {
  for (int dx = 0; dx <= 2 * radius; ++dx) {
    const float* __restrict tap = row + dx;
    for (int u = 0; u < width; ++u) {
      bad[u] += std::abs(tap[u] - center[u]) > threshold ? 1 : 0;
    }
  }
}

}  // namespace

bool DepthFilterOptions::Validate(std::string* error) const {
  if (!(min_depth >= 0.0) || !std::isfinite(min_depth)) {
    return ValidationError(error, "min_depth", min_depth,
                           "must be >= 0 and finite");
  }
  if (!(max_depth > min_depth) || !std::isfinite(max_depth)) {
    return ValidationError(
        error, "max_depth", max_depth,
        "must be finite and > min_depth (" + std::to_string(min_depth) + ")");
  }
  if (bilateral) {
    if (!(bilateral_sigma_space > 0.0)) {
      return ValidationError(error, "bilateral_sigma_space",
                             bilateral_sigma_space, "must be > 0");
    }
    if (!(bilateral_sigma_depth > 0.0)) {
      return ValidationError(error, "bilateral_sigma_depth",
                             bilateral_sigma_depth, "must be > 0");
    }
    if (bilateral_radius < 1 || bilateral_radius > 32) {
      return ValidationError(error, "bilateral_radius", bilateral_radius,
                             "must be in [1, 32]");
    }
  }
  if (erosion_radius < 0 || erosion_radius > 32) {
    return ValidationError(error, "erosion_radius", erosion_radius,
                           "must be in [0, 32]");
  }
  if (!(erosion_depth_threshold > 0.0)) {
    return ValidationError(error, "erosion_depth_threshold",
                           erosion_depth_threshold, "must be > 0");
  }
  if (!(erosion_max_fraction >= 0.0 && erosion_max_fraction <= 1.0)) {
    return ValidationError(error, "erosion_max_fraction", erosion_max_fraction,
                           "must be in [0, 1]");
  }
  return true;
}

cv::Mat GateDepth(const cv::Mat& depth, double min_depth, double max_depth) {
  CHECK_EQ(depth.type(), CV_32FC1);
  cv::Mat out(depth.size(), CV_32FC1);
  for (int v = 0; v < depth.rows; ++v) {
    const float* in_row = depth.ptr<float>(v);
    float* out_row = out.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const float d = in_row[u];
      out_row[u] = (d >= min_depth && d <= max_depth) ? d : 0.0f;
    }
  }
  return out;
}

cv::Mat BilateralFilterDepth(const cv::Mat& depth, double sigma_space,
                             double sigma_depth, int radius, int num_threads) {
  CHECK_EQ(depth.type(), CV_32FC1);
  cv::Mat out(depth.size(), CV_32FC1);  // every pixel is written
  const int width = depth.cols;
  const int height = depth.rows;
  // Spatial weights once per window offset.
  const int size = 2 * radius + 1;
  std::vector<float> spatial(size * size);
  for (int dv = -radius; dv <= radius; ++dv) {
    for (int du = -radius; du <= radius; ++du) {
      spatial[(dv + radius) * size + du + radius] = static_cast<float>(
          std::exp(-(du * du + dv * dv) / (2.0 * sigma_space * sigma_space)));
    }
  }
  // Range weights exp(-diff^2 / (2 sigma_depth^2)) up to 4 sigma (beyond,
  // exp(-8) < 4e-4 is dropped).
  const float max_diff = static_cast<float>(4.0 * sigma_depth);
  const float neg_inv_two_sigma2 =
      static_cast<float>(-1.0 / (2.0 * sigma_depth * sigma_depth));
  // Invalid pixels become a sentinel far from every depth, so the range
  // cut-off also drops them. The copy has `radius` pixels of sentinel on
  // every side, so windows need no clamping at the border.
  constexpr float kSentinel = -1e9f;
  const int padded_width = width + 2 * radius;
  const std::unique_ptr<float[]> padded =
      PaddedDepth(depth, radius, radius, kSentinel);
  ParallelFor(0, height, num_threads, [&](int64_t v) {
    std::vector<float> sum(width);
    std::vector<float> weight_sum(width);
    BilateralRow(padded.get() + static_cast<size_t>(v) * padded_width,
                 padded_width, width, radius, spatial.data(), max_diff,
                 neg_inv_two_sigma2, sum.data(), weight_sum.data(),
                 out.ptr<float>(static_cast<int>(v)));
  });
  return out;
}

cv::Mat ErodeDepthDiscontinuities(const cv::Mat& depth, int radius,
                                  double depth_threshold, double max_fraction,
                                  int num_threads) {
  CHECK_EQ(depth.type(), CV_32FC1);
  if (radius <= 0) return depth.clone();
  const int width = depth.cols;
  const int height = depth.rows;
  // Finite, so that the sentinel always lies beyond it (a valid depth is
  // below 1e30, so an infinite threshold still counts no valid tap).
  const float threshold = static_cast<float>(
      std::min<double>(depth_threshold, std::numeric_limits<float>::max()));
  // Invalid pixels become a sentinel farther than the threshold from every
  // valid depth, so "invalid or farther than the threshold" is one compare.
  // The padded copy has `radius` columns of sentinel on each side; those
  // taps lie outside the image and are subtracted again below (the image
  // border is not a discontinuity).
  constexpr float kSentinel = std::numeric_limits<float>::infinity();
  const int padded_width = width + 2 * radius;
  const std::unique_ptr<float[]> padded =
      PaddedDepth(depth, radius, 0, kSentinel);
  cv::Mat out(depth.size(), CV_32FC1);
  ParallelFor(0, height, num_threads, [&](int64_t v64) {
    const int v = static_cast<int>(v64);
    const float* center =
        padded.get() + static_cast<size_t>(v) * padded_width + radius;
    const int v_lo = std::max(0, v - radius);
    const int v_hi = std::min(height - 1, v + radius);
    std::vector<int32_t> bad(width, 0);
    for (int y = v_lo; y <= v_hi; ++y) {
      CountFarTaps(padded.get() + static_cast<size_t>(y) * padded_width, center,
                   width, radius, threshold, bad.data());
    }
    const int32_t* bad_u = bad.data();
    const int rows = v_hi - v_lo + 1;
    const int taps = 2 * radius + 1;
    float* out_row = out.ptr<float>(v);
    // Away from the left and right border every window has `taps` columns
    // inside the image.
    const int32_t interior_limit = MaxBadTaps(max_fraction, rows * taps);
    for (int u = 0; u < width; ++u) {
      const float d0 = center[u];
      int32_t limit = interior_limit;
      int32_t outside = 0;
      if (u < radius || u + radius >= width) {
        // Columns of the window inside the image; the others only added
        // sentinel taps.
        const int cols =
            std::min(width - 1, u + radius) - std::max(0, u - radius) + 1;
        outside = rows * (taps - cols);
        limit = MaxBadTaps(max_fraction, rows * cols);
      }
      out_row[u] = d0 != kSentinel && bad_u[u] - outside <= limit ? d0 : 0.0f;
    }
  });
  return out;
}

cv::Mat FilterDepth(const cv::Mat& depth, const DepthFilterOptions& options,
                    int num_threads) {
  cv::Mat result = GateDepth(depth, options.min_depth, options.max_depth);
  if (options.bilateral) {
    result = BilateralFilterDepth(result, options.bilateral_sigma_space,
                                  options.bilateral_sigma_depth,
                                  options.bilateral_radius, num_threads);
  }
  if (options.erosion_radius > 0) {
    result = ErodeDepthDiscontinuities(
        result, options.erosion_radius, options.erosion_depth_threshold,
        options.erosion_max_fraction, num_threads);
  }
  return result;
}

cv::Mat ComputeVertexMap(const cv::Mat& depth, const CameraIntrinsics& camera) {
  CHECK_EQ(depth.type(), CV_32FC1);
  CHECK_EQ(depth.cols, camera.width);
  CHECK_EQ(depth.rows, camera.height);
  cv::Mat vertices(depth.size(), CV_32FC3);
  for (int v = 0; v < depth.rows; ++v) {
    const float* d_row = depth.ptr<float>(v);
    cv::Vec3f* out = vertices.ptr<cv::Vec3f>(v);
    for (int u = 0; u < depth.cols; ++u) {
      const float d = d_row[u];
      if (!IsValidDepth(d)) {
        out[u] = cv::Vec3f(kNaN, kNaN, kNaN);
        continue;
      }
      const Vector3d p = camera.Unproject<double>(u, v, d);
      out[u] = cv::Vec3f(p.x(), p.y(), p.z());
    }
  }
  return vertices;
}

cv::Mat ComputeNormalMap(const cv::Mat& vertex_map,
                         double max_depth_jump_per_metre) {
  CHECK_EQ(vertex_map.type(), CV_32FC3);
  const int width = vertex_map.cols;
  const int height = vertex_map.rows;
  cv::Mat normals(vertex_map.size(), CV_32FC3, cv::Scalar::all(kNaN));
  auto at = [&](int u, int v) -> Vector3f {
    const cv::Vec3f& p = vertex_map.ptr<cv::Vec3f>(v)[u];
    return Vector3f(p[0], p[1], p[2]);
  };
  for (int v = 1; v + 1 < height; ++v) {
    cv::Vec3f* out = normals.ptr<cv::Vec3f>(v);
    for (int u = 1; u + 1 < width; ++u) {
      const Vector3f c = at(u, v);
      const Vector3f l = at(u - 1, v);
      const Vector3f r = at(u + 1, v);
      const Vector3f t = at(u, v - 1);
      const Vector3f b = at(u, v + 1);
      if (!c.allFinite() || !l.allFinite() || !r.allFinite() ||
          !t.allFinite() || !b.allFinite()) {
        continue;
      }
      const float jump = static_cast<float>(max_depth_jump_per_metre) * c.z();
      if (std::abs(l.z() - c.z()) > jump || std::abs(r.z() - c.z()) > jump ||
          std::abs(t.z() - c.z()) > jump || std::abs(b.z() - c.z()) > jump) {
        continue;
      }
      Vector3f n = (r - l).cross(b - t);
      const float norm = n.norm();
      if (!(norm > 0.0f)) continue;
      n /= norm;
      if (n.dot(c) > 0.0f) n = -n;  // towards the camera
      out[u] = cv::Vec3f(n.x(), n.y(), n.z());
    }
  }
  return normals;
}

cv::Mat DownsampleDepth(const cv::Mat& depth, int width, int height) {
  CHECK_EQ(depth.type(), CV_32FC1);
  CHECK_GT(width, 0);
  CHECK_GT(height, 0);
  cv::Mat out = cv::Mat::zeros(height, width, CV_32FC1);
  const double sx = static_cast<double>(depth.cols) / width;
  const double sy = static_cast<double>(depth.rows) / height;
  std::vector<float> block;
  for (int v = 0; v < height; ++v) {
    const int y0 = static_cast<int>(std::floor(v * sy));
    const int y1 = std::max(y0 + 1, static_cast<int>(std::floor((v + 1) * sy)));
    for (int u = 0; u < width; ++u) {
      const int x0 = static_cast<int>(std::floor(u * sx));
      const int x1 =
          std::max(x0 + 1, static_cast<int>(std::floor((u + 1) * sx)));
      block.clear();
      int total = 0;
      for (int y = y0; y < std::min(y1, depth.rows); ++y) {
        const float* row = depth.ptr<float>(y);
        for (int x = x0; x < std::min(x1, depth.cols); ++x) {
          ++total;
          if (IsValidDepth(row[x])) block.push_back(row[x]);
        }
      }
      if (block.empty() || 2 * static_cast<int>(block.size()) < total) {
        continue;
      }
      const size_t mid = block.size() / 2;
      std::nth_element(block.begin(), block.begin() + mid, block.end());
      out.ptr<float>(v)[u] = block[mid];
    }
  }
  return out;
}

std::vector<cv::Mat> BuildPyramid(const cv::Mat& image, int num_levels,
                                  bool is_depth) {
  CHECK_GE(num_levels, 1);
  std::vector<cv::Mat> levels;
  levels.push_back(image);
  for (int level = 1; level < num_levels; ++level) {
    const cv::Mat& prev = levels.back();
    if (prev.cols < 2 || prev.rows < 2) break;
    cv::Mat next;
    if (is_depth) {
      next = DownsampleDepth(prev, prev.cols / 2, prev.rows / 2);
    } else {
      cv::pyrDown(prev, next, cv::Size(prev.cols / 2, prev.rows / 2));
    }
    levels.push_back(next);
  }
  return levels;
}

}  // namespace bundle
