#include "libbundle/frames/frame.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "libbundle/frames/depth_filter.h"

namespace bundle {
namespace {

// A fronto-parallel plane at depth `z` with a random texture.
void MakePlaneImages(const CameraIntrinsics& camera, float z, cv::Mat* color,
                     cv::Mat* depth) {
  cv::Mat noise(camera.height / 8, camera.width / 8, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::resize(noise, *color, cv::Size(camera.width, camera.height), 0, 0,
             cv::INTER_LINEAR);
  *depth = cv::Mat(camera.height, camera.width, CV_32FC1, cv::Scalar(z));
}

TEST(DepthFilter, GateRemovesOutOfRangeAndNaN) {
  cv::Mat depth = (cv::Mat_<float>(1, 4) << 0.05f, 1.0f, 5.0f, NAN);
  const cv::Mat gated = GateDepth(depth, 0.1, 4.0);
  EXPECT_EQ(gated.at<float>(0, 0), 0.0f);
  EXPECT_EQ(gated.at<float>(0, 1), 1.0f);
  EXPECT_EQ(gated.at<float>(0, 2), 0.0f);
  EXPECT_EQ(gated.at<float>(0, 3), 0.0f);
}

TEST(DepthFilter, BilateralSmoothsNoiseButKeepsEdgesAndHoles) {
  cv::Mat depth(40, 40, CV_32FC1);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.005f);
  for (int v = 0; v < 40; ++v) {
    for (int u = 0; u < 40; ++u) {
      depth.at<float>(v, u) = (u < 20 ? 1.0f : 2.0f) + noise(rng);
    }
  }
  depth.at<float>(10, 10) = 0.0f;  // a hole stays a hole
  const cv::Mat filtered = BilateralFilterDepth(depth, 3.0, 0.05, 4, 1);
  EXPECT_EQ(filtered.at<float>(10, 10), 0.0f);
  double err_raw = 0.0;
  double err_filtered = 0.0;
  for (int v = 5; v < 35; ++v) {
    for (int u = 5; u < 35; ++u) {
      if (u == 10 && v == 10) continue;
      const float truth = u < 20 ? 1.0f : 2.0f;
      err_raw += std::abs(depth.at<float>(v, u) - truth);
      err_filtered += std::abs(filtered.at<float>(v, u) - truth);
    }
  }
  EXPECT_LT(err_filtered, 0.5 * err_raw);
  // The edge is not blurred: the pixels next to it keep their side's depth.
  EXPECT_NEAR(filtered.at<float>(20, 19), 1.0f, 0.02f);
  EXPECT_NEAR(filtered.at<float>(20, 20), 2.0f, 0.02f);
  // Same result on 2 threads.
  const cv::Mat filtered2 = BilateralFilterDepth(depth, 3.0, 0.05, 4, 2);
  EXPECT_EQ(cv::norm(filtered, filtered2, cv::NORM_INF), 0.0);
}

TEST(DepthFilter, ErosionRemovesPixelsAtDiscontinuities) {
  cv::Mat depth(30, 30, CV_32FC1, cv::Scalar(1.0f));
  depth(cv::Rect(15, 0, 15, 30)).setTo(2.0f);
  const cv::Mat eroded = ErodeDepthDiscontinuities(depth, 3, 0.05, 0.3, 2);
  EXPECT_EQ(eroded.at<float>(15, 5), 1.0f);   // far from the edge
  EXPECT_EQ(eroded.at<float>(15, 14), 0.0f);  // next to the edge
  EXPECT_EQ(eroded.at<float>(15, 15), 0.0f);
  EXPECT_EQ(eroded.at<float>(15, 25), 2.0f);
}

// The erosion rule written out tap by tap (DepthFilterOptions), for
// comparison with the vectorised ErodeDepthDiscontinuities.
cv::Mat ReferenceErosion(const cv::Mat& depth, int radius, float threshold,
                         double max_fraction) {
  cv::Mat out = depth.clone();
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const float d0 = depth.at<float>(v, u);
      if (!IsValidDepth(d0)) {
        out.at<float>(v, u) = 0.0f;
        continue;
      }
      int bad = 0;
      int total = 0;
      for (int y = v - radius; y <= v + radius; ++y) {
        for (int x = u - radius; x <= u + radius; ++x) {
          if (y < 0 || x < 0 || y >= depth.rows || x >= depth.cols) continue;
          ++total;
          const float d = depth.at<float>(y, x);
          if (!IsValidDepth(d) || std::abs(d - d0) > threshold) ++bad;
        }
      }
      if (bad > max_fraction * total) out.at<float>(v, u) = 0.0f;
    }
  }
  return out;
}

// Steps, holes (0, NaN, inf) and noise, up to the image border.
cv::Mat RandomSteppedDepth(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(-0.03f, 0.03f);
  std::uniform_int_distribution<int> pick(0, 19);
  cv::Mat depth(height, width, CV_32FC1);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      float d = (u * 7 / width + v * 3 / height) % 3 == 0 ? 1.0f : 1.6f;
      d += noise(rng);
      const int k = pick(rng);
      if (k == 0) d = 0.0f;
      if (k == 1) d = NAN;
      if (k == 2) d = INFINITY;
      depth.at<float>(v, u) = d;
    }
  }
  return depth;
}

TEST(DepthFilter, ErosionEqualsTheTapByTapRuleOnEveryPixel) {
  for (const int radius : {1, 3, 5}) {
    for (const double fraction : {0.0, 0.3, 0.75}) {
      const cv::Mat depth = RandomSteppedDepth(37, 23, 11 + radius);
      const cv::Mat expected = ReferenceErosion(depth, radius, 0.05f, fraction);
      for (const int threads : {1, 2}) {
        const cv::Mat eroded =
            ErodeDepthDiscontinuities(depth, radius, 0.05, fraction, threads);
        ASSERT_EQ(eroded.size(), depth.size());
        int differing = 0;
        for (int v = 0; v < depth.rows; ++v) {
          for (int u = 0; u < depth.cols; ++u) {
            // Bitwise: 0 stays 0, kept pixels keep their exact depth.
            differing += eroded.at<float>(v, u) != expected.at<float>(v, u);
          }
        }
        EXPECT_EQ(differing, 0) << "radius " << radius << " fraction "
                                << fraction << " threads " << threads;
      }
    }
  }
  // A window wider than the image.
  const cv::Mat small = RandomSteppedDepth(4, 3, 5);
  const cv::Mat expected = ReferenceErosion(small, 6, 0.05f, 0.3);
  EXPECT_EQ(cv::norm(ErodeDepthDiscontinuities(small, 6, 0.05, 0.3, 1),
                     expected, cv::NORM_INF),
            0.0);
}

// The bilateral filter written out with exact weights: Gaussian in pixels
// and in depth difference, taps beyond 4 sigma_depth and invalid ones left
// out (DepthFilterOptions).
cv::Mat ReferenceBilateral(const cv::Mat& depth, double sigma_space,
                           double sigma_depth, int radius) {
  cv::Mat out = cv::Mat::zeros(depth.size(), CV_32FC1);
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const double d0 = depth.at<float>(v, u);
      if (!IsValidDepth(d0)) continue;
      double sum = 0.0;
      double weight_sum = 0.0;
      for (int y = v - radius; y <= v + radius; ++y) {
        for (int x = u - radius; x <= u + radius; ++x) {
          if (y < 0 || x < 0 || y >= depth.rows || x >= depth.cols) continue;
          const double d = depth.at<float>(y, x);
          if (!IsValidDepth(d) || std::abs(d - d0) >= 4.0 * sigma_depth) {
            continue;
          }
          const double w = std::exp(-((x - u) * (x - u) + (y - v) * (y - v)) /
                                    (2.0 * sigma_space * sigma_space)) *
                           std::exp(-(d - d0) * (d - d0) /
                                    (2.0 * sigma_depth * sigma_depth));
          sum += w * d;
          weight_sum += w;
        }
      }
      out.at<float>(v, u) = static_cast<float>(sum / weight_sum);
    }
  }
  return out;
}

TEST(DepthFilter, BilateralMatchesExactWeightsOnEveryPixel) {
  for (const int radius : {1, 5, 8}) {
    const cv::Mat depth = RandomSteppedDepth(41, 29, 23 + radius);
    const cv::Mat expected = ReferenceBilateral(depth, 5.0, 0.1, radius);
    const cv::Mat filtered = BilateralFilterDepth(depth, 5.0, 0.1, radius, 1);
    double max_error = 0.0;
    for (int v = 0; v < depth.rows; ++v) {
      for (int u = 0; u < depth.cols; ++u) {
        const float e = expected.at<float>(v, u);
        const float f = filtered.at<float>(v, u);
        // Holes stay holes, valid pixels stay valid.
        ASSERT_EQ(e == 0.0f, f == 0.0f) << "pixel " << u << "," << v;
        max_error = std::max<double>(max_error, std::abs(e - f));
      }
    }
    // Depths 1 and 1.6 m with 3 cm noise: the range weights are tabulated
    // (measured: at most 8 um off).
    EXPECT_LT(max_error, 5e-5) << "radius " << radius;
    EXPECT_EQ(
        cv::norm(filtered, BilateralFilterDepth(depth, 5.0, 0.1, radius, 2),
                 cv::NORM_INF),
        0.0);
  }
}

TEST(DepthFilter, NormalsOfATiltedPlanePointToTheCamera) {
  CameraIntrinsics camera;
  camera.width = 64;
  camera.height = 48;
  camera.fx = camera.fy = 50.0;
  camera.cx = 31.5;
  camera.cy = 23.5;
  // Plane n . p = d with n = (0, sin a, -cos a) (facing the camera).
  const double a = 0.4;
  const Vector3d n(0.0, std::sin(a), -std::cos(a));
  const double d = -1.5;
  cv::Mat depth(camera.height, camera.width, CV_32FC1);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Vector3d ray = camera.Unproject<double>(u, v, 1.0);
      depth.at<float>(v, u) = static_cast<float>(d / n.dot(ray));
    }
  }
  const cv::Mat vertices = ComputeVertexMap(depth, camera);
  const cv::Mat normals = ComputeNormalMap(vertices);
  const cv::Vec3f nc = normals.at<cv::Vec3f>(24, 32);
  EXPECT_NEAR(nc[0], n.x(), 1e-3);
  EXPECT_NEAR(nc[1], n.y(), 1e-3);
  EXPECT_NEAR(nc[2], n.z(), 1e-3);
  EXPECT_TRUE(std::isnan(normals.at<cv::Vec3f>(0, 0)[0]));  // border
}

TEST(DepthFilter, DownsampleTakesBlockMedianAndDropsSparseBlocks) {
  cv::Mat depth(8, 8, CV_32FC1, cv::Scalar(1.0f));
  depth.at<float>(0, 0) = 3.0f;  // an outlier does not move the median
  depth(cv::Rect(4, 4, 4, 4)).setTo(0.0f);
  depth.at<float>(5, 5) = 2.0f;  // 1 of 16 valid: block invalid
  const cv::Mat small = DownsampleDepth(depth, 2, 2);
  EXPECT_EQ(small.at<float>(0, 0), 1.0f);
  EXPECT_EQ(small.at<float>(1, 1), 0.0f);
  const std::vector<cv::Mat> pyramid = BuildPyramid(depth, 3, true);
  ASSERT_EQ(pyramid.size(), 3u);
  EXPECT_EQ(pyramid[2].cols, 2);
}

TEST(FrameOptions, ValidateNamesTheKey) {
  FrameOptions options;
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;
  options.dense.width = 0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "dense.width = 0; must be >= 3");
  options = FrameOptions();
  options.depth.max_depth = 0.05;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("depth.max_depth = 0.05", 0), 0u) << error;
}

TEST(Frame, PreprocessRejectsBadInput) {
  CameraIntrinsics camera;
  cv::Mat color;
  cv::Mat depth;
  MakePlaneImages(camera, 1.0f, &color, &depth);
  cv::Mat depth16;
  depth.convertTo(depth16, CV_16UC1);
  EXPECT_EQ(
      PreprocessFrame(color, depth16, camera, FrameOptions()).status().code(),
      StatusCode::kDataError);
  cv::Mat small_color;
  cv::resize(color, small_color, cv::Size(320, 240));
  const Status status =
      PreprocessFrame(small_color, depth, camera, FrameOptions()).status();
  EXPECT_EQ(status.code(), StatusCode::kDataError);
  EXPECT_NE(status.message().find("320x240"), std::string::npos);
  FrameOptions bad;
  bad.depth.bilateral_radius = 0;
  EXPECT_EQ(PreprocessFrame(color, depth, camera, bad).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(Frame, DenseCacheOfAPlane) {
  CameraIntrinsics camera;
  cv::Mat color;
  cv::Mat depth;
  MakePlaneImages(camera, 1.5f, &color, &depth);
  for (const auto& [w, h] : {std::pair<int, int>{80, 60}, {160, 120}}) {
    FrameOptions options;
    options.dense.width = w;
    options.dense.height = h;
    StatusOr<FrameImages> images =
        PreprocessFrame(color, depth, camera, options);
    ASSERT_TRUE(images.ok()) << images.status().ToString();
    ASSERT_EQ(images->intensity_pyramid.size(), 3u);
    EXPECT_EQ(images->intensity_pyramid[1].cols, 320);
    const DenseFrame dense = BuildDenseFrame(*images, options.dense);
    std::string error;
    ASSERT_TRUE(dense.Validate(&error)) << error;
    EXPECT_EQ(dense.width, w);
    EXPECT_DOUBLE_EQ(dense.camera.fx, camera.fx * w / 640.0);
    const size_t center = dense.Index(w / 2, h / 2);
    EXPECT_NEAR(dense.depth[center], 1.5f, 1e-4);
    ASSERT_TRUE(dense.HasValidNormal(center));
    EXPECT_NEAR(dense.normals[center].z(), -1.0f, 1e-3);
    EXPECT_TRUE(std::isfinite(dense.gradient_u[center]));
    EXPECT_TRUE(std::isnan(dense.gradient_u[0]));
    EXPECT_GE(dense.intensity[center], 0.0f);
    EXPECT_LE(dense.intensity[center], 1.0f);
    // The image border is not a discontinuity: it stays valid.
    EXPECT_TRUE(dense.HasValidDepth(0));
  }
}

TEST(Frame, UndistortionUsesThePinholeCamera) {
  CameraIntrinsics camera;
  camera.k1 = 0.2624;
  camera.k2 = -0.9531;
  camera.p1 = -0.0054;
  camera.p2 = 0.0026;
  camera.k3 = 1.1633;
  // A raw (distorted) image of one bright dot at a known 3-D point.
  const Vector3d point(0.3, -0.2, 1.0);
  Vector2d distorted;
  ASSERT_TRUE(camera.ProjectDistorted(point, &distorted));
  cv::Mat color(camera.height, camera.width, CV_8UC3, cv::Scalar::all(0));
  cv::circle(color,
             cv::Point(std::lround(distorted.x()), std::lround(distorted.y())),
             3, cv::Scalar::all(255), cv::FILLED);
  cv::Mat depth(camera.height, camera.width, CV_32FC1, cv::Scalar(1.0f));
  depth(cv::Rect(0, 0, 40, 480)).setTo(2.0f);
  const cv::Mat depth_before = depth.clone();
  const cv::Mat color_before = color.clone();
  StatusOr<FrameImages> images =
      PreprocessFrame(color, depth, camera, FrameOptions());
  ASSERT_TRUE(images.ok()) << images.status().ToString();
  // The inputs are left as they were.
  EXPECT_EQ(cv::norm(depth, depth_before, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(color, color_before, cv::NORM_INF), 0.0);
  EXPECT_FALSE(images->camera.HasDistortion());
  Vector2d pinhole;
  ASSERT_TRUE(images->camera.Project(point, &pinhole));
  cv::Point max_loc;
  cv::Mat blurred;
  cv::GaussianBlur(images->gray, blurred, cv::Size(9, 9), 0);
  cv::minMaxLoc(blurred, nullptr, nullptr, nullptr, &max_loc);
  EXPECT_NEAR(max_loc.x, pinhole.x(), 1.5);
  EXPECT_NEAR(max_loc.y, pinhole.y(), 1.5);
}

}  // namespace
}  // namespace bundle
