#include "libbundle/features/internal/descriptor_dots.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "libbundle/features/feature_extractor.h"
#include "libbundle/frames/frame.h"

namespace bundle {
namespace internal {
namespace {

// Every (data, query) product summed directly in double.
std::vector<double> ReferenceDots(const std::vector<float>& data, int num_data,
                                  const std::vector<float>& queries,
                                  int num_queries, int dim) {
  std::vector<double> out(static_cast<size_t>(num_data) * num_queries);
  for (int q = 0; q < num_queries; ++q) {
    for (int d = 0; d < num_data; ++d) {
      double sum = 0.0;
      for (int k = 0; k < dim; ++k) {
        sum += static_cast<double>(data[d * dim + k]) * queries[q * dim + k];
      }
      out[static_cast<size_t>(q) * num_data + d] = sum;
    }
  }
  return out;
}

std::vector<float> RandomRows(int rows, int dim, bool integers,
                              std::mt19937* rng) {
  std::uniform_real_distribution<float> real(-1.0f, 1.0f);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<float> out(static_cast<size_t>(rows) * dim);
  for (float& v : out) {
    v = integers ? static_cast<float>(byte(*rng)) : real(*rng);
  }
  return out;
}

// Sizes that exercise the 4 x 2 blocks and both remainders; dims with and
// without the AVX2 kernel.
TEST(DescriptorDots, BothPathsMatchTheDirectSum) {
  std::mt19937 rng(7);
  for (const int dim : {128, 32, 12}) {
    for (const int num_data : {1, 4, 7, 33}) {
      for (const int num_queries : {1, 2, 5}) {
        const std::vector<float> data = RandomRows(num_data, dim, false, &rng);
        const std::vector<float> queries =
            RandomRows(num_queries, dim, false, &rng);
        const std::vector<double> expected =
            ReferenceDots(data, num_data, queries, num_queries, dim);
        std::vector<float> fast(expected.size());
        std::vector<float> portable(expected.size());
        DescriptorDots(data.data(), num_data, queries.data(), num_queries, dim,
                       fast.data());
        DescriptorDotsPortable(data.data(), num_data, queries.data(),
                               num_queries, dim, portable.data());
        for (size_t i = 0; i < expected.size(); ++i) {
          SCOPED_TRACE("dim " + std::to_string(dim) + " data " +
                       std::to_string(num_data) + " queries " +
                       std::to_string(num_queries) + " entry " +
                       std::to_string(i));
          EXPECT_NEAR(fast[i], expected[i], 1e-4 * dim);
          EXPECT_NEAR(portable[i], expected[i], 1e-4 * dim);
        }
      }
    }
  }
}

// SIFT's descriptors hold integers in [0, 255]: every partial sum is an
// integer below 2^24, so both paths are exact whatever their order.
TEST(DescriptorDots, IntegerDescriptorsAreExactOnBothPaths) {
  std::mt19937 rng(11);
  const int dim = 128;
  const int num_data = 37;
  const int num_queries = 9;
  const std::vector<float> data = RandomRows(num_data, dim, true, &rng);
  const std::vector<float> queries = RandomRows(num_queries, dim, true, &rng);
  const std::vector<double> expected =
      ReferenceDots(data, num_data, queries, num_queries, dim);
  std::vector<float> fast(expected.size());
  std::vector<float> portable(expected.size());
  DescriptorDots(data.data(), num_data, queries.data(), num_queries, dim,
                 fast.data());
  DescriptorDotsPortable(data.data(), num_data, queries.data(), num_queries,
                         dim, portable.data());
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(static_cast<double>(fast[i]), expected[i]) << i;
    EXPECT_EQ(static_cast<double>(portable[i]), expected[i]) << i;
  }
  std::printf("AVX2 kernel %s on this CPU\n",
              DescriptorDotsUseAvx2(dim) ? "used" : "not available");
}

// The premise of the exactness: OpenCV's SIFT descriptors are integers.
TEST(DescriptorDots, SiftDescriptorsAreIntegerValued) {
  cv::Mat noise(60, 80, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat color;
  cv::resize(noise, color, cv::Size(640, 480), 0, 0, cv::INTER_CUBIC);
  const cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(1.2f));
  StatusOr<Frame> frame = MakeFrame(color, depth, CameraIntrinsics(),
                                    FrameOptions(), FeatureOptions());
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  ASSERT_GT(frame->descriptors.rows, 100);
  ASSERT_EQ(frame->descriptors.type(), CV_32F);
  for (int r = 0; r < frame->descriptors.rows; ++r) {
    for (int c = 0; c < frame->descriptors.cols; ++c) {
      const float v = frame->descriptors.at<float>(r, c);
      ASSERT_EQ(v, std::nearbyint(v)) << r << "," << c;
      ASSERT_GE(v, 0.0f);
      ASSERT_LE(v, 255.0f);
    }
  }
}

}  // namespace
}  // namespace internal
}  // namespace bundle
