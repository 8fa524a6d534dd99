#include <cmath>
#include <iostream>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "libbundle/features/feature_extractor.h"
#include "libbundle/features/feature_matcher.h"

namespace bundle {
namespace {

// A random blob texture on a fronto-parallel plane at depth 1.2 m; the left
// quarter of the depth is missing.
void MakeImages(cv::Mat* color, cv::Mat* depth, int seed = 1) {
  cv::Mat noise(60, 80, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::resize(noise, *color, cv::Size(640, 480), 0, 0, cv::INTER_CUBIC);
  *depth = cv::Mat(480, 640, CV_32FC1, cv::Scalar(1.2f));
  (*depth)(cv::Rect(0, 0, 160, 480)).setTo(0.0f);
}

Frame MakeTestFrame(const FeatureOptions& options, int seed = 1) {
  cv::Mat color;
  cv::Mat depth;
  MakeImages(&color, &depth, seed);
  StatusOr<Frame> frame =
      MakeFrame(color, depth, CameraIntrinsics(), FrameOptions(), options);
  CHECK(frame.ok()) << frame.status().ToString();
  return std::move(frame).value();
}

Frame MakeTestFrame(FeatureType type, int max_features, int seed = 1) {
  FeatureOptions options;
  options.type = type;
  options.max_num_features = max_features;
  return MakeTestFrame(options, seed);
}

TEST(FeatureOptions, ValidateNamesTheKey) {
  FeatureOptions options;
  std::string error;
  EXPECT_TRUE(options.Validate(&error));
  options.max_num_features = 0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "max_num_features = 0; must be > 0");
  options = FeatureOptions();
  options.sift_first_octave = 1;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "sift_first_octave = 1; must be -1 (doubled image) or 0");
  options = FeatureOptions();
  options.sift_oversample = 0.5;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error,
            "sift_oversample = 0.5; must be 0 (describe every key) or "
            ">= 1");
  options.sift_oversample = 0.0;
  EXPECT_TRUE(options.Validate(&error));
  FeatureType type;
  EXPECT_TRUE(ParseFeatureType("orb", &type));
  EXPECT_EQ(type, FeatureType::kOrb);
  EXPECT_FALSE(ParseFeatureType("surf", &type));
}

TEST(FeatureExtractor, KeysHaveDepthAndRespectTheLimit) {
  for (const FeatureType type : {FeatureType::kSift, FeatureType::kOrb}) {
    const Frame frame = MakeTestFrame(type, 300);
    EXPECT_GT(frame.keypoints.size(), 200u) << FeatureTypeName(type);
    EXPECT_LE(frame.keypoints.size(), 300u);
    EXPECT_EQ(frame.descriptors.rows, static_cast<int>(frame.keypoints.size()));
    EXPECT_EQ(frame.descriptors.type(),
              type == FeatureType::kSift ? CV_32F : CV_8U);
    for (const Keypoint& kp : frame.keypoints) {
      // No key where depth is missing; all lifted onto the plane.
      EXPECT_GE(kp.pixel.x(), 159.0f);
      EXPECT_NEAR(kp.point_in_cam.z(), 1.2, 1e-4);
      const Vector3d ray = frame.camera.Unproject<double>(
          kp.pixel.x(), kp.pixel.y(), kp.point_in_cam.z());
      EXPECT_NEAR((ray - kp.point_in_cam).norm(), 0.0, 1e-9);
    }
    // Strongest first.
    for (size_t k = 1; k < frame.keypoints.size(); ++k) {
      EXPECT_GE(frame.keypoints[k - 1].response, frame.keypoints[k].response);
    }
  }
}

TEST(FeatureExtractor, DeterministicRunToRun) {
  const Frame a = MakeTestFrame(FeatureType::kSift, 1024);
  const Frame b = MakeTestFrame(FeatureType::kSift, 1024);
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  for (size_t k = 0; k < a.keypoints.size(); ++k) {
    EXPECT_EQ(a.keypoints[k].pixel, b.keypoints[k].pixel);
  }
  EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_INF), 0.0);
}

// The descriptor budget only skips keys that could not be kept: the same
// keys and descriptor bits as describing every detection.
TEST(FeatureExtractor, DescriptorBudgetKeepsTheSameKeys) {
  for (const int first_octave : {-1, 0}) {
    FeatureOptions all;
    all.max_num_features = 300;
    all.sift_first_octave = first_octave;
    all.sift_oversample = 0.0;
    FeatureOptions budget = all;
    budget.sift_oversample = 2.0;
    const Frame a = MakeTestFrame(all);
    const Frame b = MakeTestFrame(budget);
    ASSERT_EQ(a.keypoints.size(), b.keypoints.size()) << first_octave;
    for (size_t k = 0; k < a.keypoints.size(); ++k) {
      EXPECT_EQ(a.keypoints[k].pixel, b.keypoints[k].pixel);
      EXPECT_EQ(a.keypoints[k].octave, b.keypoints[k].octave);
    }
    EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_INF), 0.0);
  }
}

// SIFT from the image's own resolution finds the keys of the doubled-image
// scale space that are coarser than its first octave, at the same
// full-resolution pixels (within the doubled path's quarter-pixel offset and
// the halving's rounding), with octave 0 as its finest.
TEST(FeatureExtractor, FirstOctaveZeroKeepsFullResolutionPixels) {
  FeatureOptions doubled;
  doubled.max_num_features = 2000;
  FeatureOptions own = doubled;
  own.sift_first_octave = 0;
  const Frame a = MakeTestFrame(doubled);
  const Frame b = MakeTestFrame(own);
  ASSERT_GT(b.keypoints.size(), 100u);
  EXPECT_EQ(b.descriptors.rows, static_cast<int>(b.keypoints.size()));
  int num_matched = 0;
  for (const Keypoint& kp : b.keypoints) {
    EXPECT_GE(kp.octave & 255, 0);
    EXPECT_LT(kp.octave & 255, 128);  // no negative octave
    EXPECT_GE(kp.pixel.x(), 159.0f);  // depth is missing left of it
    EXPECT_NEAR(kp.point_in_cam.z(), 1.2, 1e-4);
    for (const Keypoint& other : a.keypoints) {
      if ((other.pixel - kp.pixel).norm() < 1.0f &&
          std::abs(other.size / kp.size - 1.0f) < 0.25f) {
        ++num_matched;
        break;
      }
    }
  }
  std::cout << num_matched << " of " << b.keypoints.size()
            << " keys from octave 0 are keys of the doubled scale space ("
            << a.keypoints.size() << " keys)\n";
  EXPECT_GT(num_matched, 0.7 * b.keypoints.size());
}

TEST(FeatureMatcher, MatchesAnImageToItselfOneToOne) {
  for (const FeatureType type : {FeatureType::kSift, FeatureType::kOrb}) {
    const Frame frame = MakeTestFrame(type, 500);
    MatchingOptions options;
    options.hamming_index = HammingIndex::kLinear;
    options.mutual = true;
    std::vector<FeatureMatch> matches;
    ASSERT_TRUE(MatchFrames(frame, frame, options, &matches).ok());
    ASSERT_EQ(matches.size(), 128u) << FeatureTypeName(type);
    for (const FeatureMatch& m : matches) {
      EXPECT_EQ(m.index_i, m.index_j);
      EXPECT_EQ(m.distance, 0.0f);
    }
  }
}

TEST(FeatureMatcher, RatioTestRejectsUnrelatedImages) {
  const Frame a = MakeTestFrame(FeatureType::kSift, 500, 1);
  const Frame b = MakeTestFrame(FeatureType::kSift, 500, 2);
  MatchingOptions options;
  std::vector<FeatureMatch> self;
  std::vector<FeatureMatch> other;
  options.max_num_matches = 100000;
  ASSERT_TRUE(MatchFrames(a, a, options, &self).ok());
  ASSERT_TRUE(MatchFrames(a, b, options, &other).ok());
  EXPECT_GT(self.size(), 400u);
  EXPECT_LT(other.size(), self.size() / 5);
  options.ratio = 0.5;
  std::vector<FeatureMatch> strict;
  ASSERT_TRUE(MatchFrames(a, b, options, &strict).ok());
  EXPECT_LT(strict.size(), other.size() + 1);
}

TEST(FeatureMatcher, KdTreeIsExactAndSorted) {
  const Frame a = MakeTestFrame(FeatureType::kSift, 400, 1);
  cv::Mat color;
  cv::Mat depth;
  MakeImages(&color, &depth, 1);
  // A shifted copy: the same texture 12 pixels to the right.
  cv::Mat shifted = cv::Mat::zeros(color.size(), color.type());
  color(cv::Rect(0, 0, 628, 480)).copyTo(shifted(cv::Rect(12, 0, 628, 480)));
  StatusOr<Frame> b = MakeFrame(shifted, depth, CameraIntrinsics(),
                                FrameOptions(), FeatureOptions());
  ASSERT_TRUE(b.ok());
  MatchingOptions options;
  options.max_num_matches = 100000;
  std::vector<FeatureMatch> matches;
  ASSERT_TRUE(MatchFrames(a, *b, options, &matches).ok());
  ASSERT_GT(matches.size(), 50u);
  int shifted_ok = 0;
  for (size_t k = 0; k < matches.size(); ++k) {
    const FeatureMatch& m = matches[k];
    if (k > 0) EXPECT_LE(matches[k - 1].distance, m.distance);
    // Exact nearest neighbour: no descriptor of b is closer.
    const cv::Mat query = a.descriptors.row(m.index_i);
    double best = INFINITY;
    for (int j = 0; j < b->descriptors.rows; ++j) {
      best = std::min(best, cv::norm(query, b->descriptors.row(j)));
    }
    EXPECT_NEAR(m.distance, best, 1e-3 * (1.0 + best));
    const Eigen::Vector2f d =
        b->keypoints[m.index_j].pixel - a.keypoints[m.index_i].pixel;
    if (std::abs(d.x() - 12.0f) < 1.0f && std::abs(d.y()) < 1.0f) ++shifted_ok;
  }
  EXPECT_GT(shifted_ok, 0.95 * matches.size());
}

TEST(FeatureMatcher, BadInputIsAnError) {
  MatchingOptions options;
  std::vector<FeatureMatch> matches;
  const cv::Mat a(10, 128, CV_32F, cv::Scalar(0));
  const cv::Mat b(10, 32, CV_8U, cv::Scalar(0));
  EXPECT_EQ(MatchDescriptors(a, b, options, &matches).code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(MatchDescriptors(a, cv::Mat(), options, &matches).ok());
  EXPECT_TRUE(matches.empty());
  options.ratio = 1.5;
  std::string error;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "ratio = 1.5; must be in (0, 1]");
}

}  // namespace
}  // namespace bundle
