#include "libbundle/frames/depth_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include "libbundle/util/parallel_for.h"
#include "libbundle/util/validation.h"

namespace bundle {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

}  // namespace

bool DepthFilterOptions::Validate(std::string* error,
                                  const std::string& prefix) const {
  const std::string p = prefix + ".";
  if (!(min_depth >= 0.0) || !std::isfinite(min_depth)) {
    return ValidationError(error, p + "min_depth", min_depth,
                           "must be >= 0 and finite");
  }
  if (!(max_depth > min_depth) || !std::isfinite(max_depth)) {
    return ValidationError(
        error, p + "max_depth", max_depth,
        "must be finite and > min_depth (" + std::to_string(min_depth) + ")");
  }
  if (bilateral) {
    if (!(bilateral_sigma_space > 0.0)) {
      return ValidationError(error, p + "bilateral_sigma_space",
                             bilateral_sigma_space, "must be > 0");
    }
    if (!(bilateral_sigma_depth > 0.0)) {
      return ValidationError(error, p + "bilateral_sigma_depth",
                             bilateral_sigma_depth, "must be > 0");
    }
    if (bilateral_radius < 1 || bilateral_radius > 32) {
      return ValidationError(error, p + "bilateral_radius", bilateral_radius,
                             "must be in [1, 32]");
    }
  }
  if (erosion_radius < 0 || erosion_radius > 32) {
    return ValidationError(error, p + "erosion_radius", erosion_radius,
                           "must be in [0, 32]");
  }
  if (!(erosion_depth_threshold > 0.0)) {
    return ValidationError(error, p + "erosion_depth_threshold",
                           erosion_depth_threshold, "must be > 0");
  }
  if (!(erosion_max_fraction >= 0.0 && erosion_max_fraction <= 1.0)) {
    return ValidationError(error, p + "erosion_max_fraction",
                           erosion_max_fraction, "must be in [0, 1]");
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
  cv::Mat out = cv::Mat::zeros(depth.size(), CV_32FC1);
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
  // Range weights from a table over |depth difference| up to 4 sigma
  // (beyond, exp(-8) < 4e-4 is dropped); exp per tap dominated the cost.
  constexpr int kTableSize = 1024;
  const float max_diff = static_cast<float>(4.0 * sigma_depth);
  const float to_bin = (kTableSize - 1) / max_diff;
  std::vector<float> range_weight(kTableSize);
  for (int k = 0; k < kTableSize; ++k) {
    const double diff = k / static_cast<double>(to_bin);
    range_weight[k] = static_cast<float>(
        std::exp(-diff * diff / (2.0 * sigma_depth * sigma_depth)));
  }
  // Invalid pixels become a sentinel far from every depth, so the range
  // check below also skips them (one branch per tap instead of two).
  cv::Mat padded(depth.size(), CV_32FC1);
  for (int v = 0; v < height; ++v) {
    const float* in = depth.ptr<float>(v);
    float* p = padded.ptr<float>(v);
    for (int u = 0; u < width; ++u) p[u] = IsValidDepth(in[u]) ? in[u] : -1e9f;
  }
  ParallelFor(0, height, num_threads, [&](int64_t v) {
    float* out_row = out.ptr<float>(v);
    const float* center_row = depth.ptr<float>(v);
    for (int u = 0; u < width; ++u) {
      const float d0 = center_row[u];
      if (!IsValidDepth(d0)) continue;
      float sum = 0.0f;
      float weight_sum = 0.0f;
      const int v_lo = std::max<int>(0, v - radius);
      const int v_hi = std::min<int>(height - 1, v + radius);
      const int u_lo = std::max(0, u - radius);
      const int u_hi = std::min(width - 1, u + radius);
      for (int y = v_lo; y <= v_hi; ++y) {
        const float* row = padded.ptr<float>(y);
        // Spatial weights of row y, indexed by x - u (in [-radius, radius]).
        const float* w_row = spatial.data() + (y - v + radius) * size + radius;
        for (int x = u_lo; x <= u_hi; ++x) {
          const float d = row[x];
          const float diff = std::abs(d - d0);
          if (!(diff < max_diff)) continue;
          const float w = w_row[x - u] *
                          range_weight[static_cast<int>(diff * to_bin + 0.5f)];
          sum += w * d;
          weight_sum += w;
        }
      }
      out_row[u] = sum / weight_sum;  // weight_sum >= 1 (the centre)
    }
  });
  return out;
}

cv::Mat ErodeDepthDiscontinuities(const cv::Mat& depth, int radius,
                                  double depth_threshold, double max_fraction,
                                  int num_threads) {
  CHECK_EQ(depth.type(), CV_32FC1);
  if (radius <= 0) return depth.clone();
  cv::Mat out = depth.clone();
  const int width = depth.cols;
  const int height = depth.rows;
  const float threshold = static_cast<float>(depth_threshold);
  ParallelFor(0, height, num_threads, [&](int64_t v) {
    float* out_row = out.ptr<float>(v);
    const float* center_row = depth.ptr<float>(v);
    for (int u = 0; u < width; ++u) {
      const float d0 = center_row[u];
      if (!IsValidDepth(d0)) {
        out_row[u] = 0.0f;
        continue;
      }
      int bad = 0;
      int total = 0;
      for (int y = static_cast<int>(v) - radius; y <= v + radius; ++y) {
        for (int x = u - radius; x <= u + radius; ++x) {
          // The image border is not a discontinuity: skip what lies outside.
          if (y < 0 || x < 0 || y >= height || x >= width) continue;
          ++total;
          const float d = depth.ptr<float>(y)[x];
          if (!IsValidDepth(d) || std::abs(d - d0) > threshold) ++bad;
        }
      }
      if (bad > max_fraction * total) out_row[u] = 0.0f;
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
