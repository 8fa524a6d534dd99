#include "libbundle/features/feature_extractor.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "libbundle/frames/depth_filter.h"
#include "libbundle/util/validation.h"

namespace bundle {
namespace {

// Depth at the nearest pixel (or the window median), 0 when invalid.
float DepthAt(const cv::Mat& depth, float x, float y, int radius) {
  const int u = static_cast<int>(std::lround(x));
  const int v = static_cast<int>(std::lround(y));
  if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) return 0.0f;
  const float center = depth.ptr<float>(v)[u];
  if (!IsValidDepth(center)) return 0.0f;
  if (radius == 0) return center;
  std::vector<float> values;
  for (int y1 = std::max(0, v - radius);
       y1 <= std::min(depth.rows - 1, v + radius); ++y1) {
    for (int x1 = std::max(0, u - radius);
         x1 <= std::min(depth.cols - 1, u + radius); ++x1) {
      const float d = depth.ptr<float>(y1)[x1];
      if (IsValidDepth(d)) values.push_back(d);
    }
  }
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

// Strongest first; ties broken by position and shape so the order is total.
bool StrongerKeypoint(const cv::KeyPoint& a, const cv::KeyPoint& b) {
  return std::make_tuple(-a.response, a.pt.y, a.pt.x, a.size, a.angle,
                         a.octave) < std::make_tuple(-b.response, b.pt.y,
                                                     b.pt.x, b.size, b.angle,
                                                     b.octave);
}

Keypoint ToKeypoint(const cv::KeyPoint& kp, const Vector3d& point_in_cam) {
  Keypoint out;
  out.pixel = Eigen::Vector2f(kp.pt.x, kp.pt.y);
  out.size = kp.size;
  out.angle = kp.angle;
  out.response = kp.response;
  out.octave = kp.octave;
  out.point_in_cam = point_in_cam;
  return out;
}

// SIFT in one pass: detectAndCompute describes the detected keys from the
// scale space it detected them in, and the best max_num_features keys with
// depth keep their rows. detect() followed by compute() on the kept keys
// built the Gaussian pyramid (on the doubled image) twice: 43 of 129 ms CPU
// per 640x480 TUM frame went into the second build. The descriptors are the
// same bits as compute()'s whenever a kept key lies in the doubled octave
// (compute() starts its pyramid at the lowest octave among the keys it is
// given). With sift_oversample, the detector's own response budget
// (nfeatures: KeyPointsFilter::retainBest before the descriptors) keeps
// OpenCV from describing keys that could never be kept.
//
// sift_first_octave = 0: OpenCV 4.6 always doubles the image first
// (createInitialImage with firstOctave = -1 is hard-coded), so SIFT runs on
// the image halved by area averaging; its doubled first octave then has the
// full resolution's pixel grid: pixel j of it is pixel j of the full image
// (the halving averages pixels 2i, 2i + 1; the doubling samples the halved
// image at j / 2 - 1/4), and OpenCV reports it at j / 2. The blur the
// halving (box, sigma 0.5 px) and the linear doubling (0.87 px) add to the
// camera's 0.5 px is 1.12 px where OpenCV assumes 1 px for a doubled image,
// so the first octave starts at sigma 1.68 px instead of the full image's
// 1.6 px: nearly the full image's octave-0 scale space, at a quarter of the
// doubled image's cost.
Status DetectAndDescribeSift(cv::Feature2D& sift, const FrameImages& images,
                             const cv::Mat& mask, const FeatureOptions& options,
                             std::vector<Keypoint>* keypoints,
                             cv::Mat* descriptors) {
  std::vector<cv::KeyPoint> detected;
  cv::Mat described;
  if (options.sift_first_octave == 0) {
    cv::Mat half;
    cv::resize(images.gray, half,
               cv::Size(std::max(1, images.gray.cols / 2),
                        std::max(1, images.gray.rows / 2)),
               0, 0, cv::INTER_AREA);
    sift.detectAndCompute(half, cv::noArray(), detected, described);
    const float scale_x = static_cast<float>(images.gray.cols) / half.cols;
    const float scale_y = static_cast<float>(images.gray.rows) / half.rows;
    for (cv::KeyPoint& kp : detected) {
      // Half-image coordinates h (OpenCV's, see above) to full-resolution
      // pixels: (h + 1/4) * scale - 1/2, i.e. 2 h for an even size.
      kp.pt.x = (kp.pt.x + 0.25f) * scale_x - 0.5f;
      kp.pt.y = (kp.pt.y + 0.25f) * scale_y - 0.5f;
      kp.size *= 0.5f * (scale_x + scale_y);
      // Packed octave (low byte, signed) one up: octave -1 of the halved
      // image is octave 0 of the full one.
      int octave = kp.octave & 255;
      octave = octave < 128 ? octave : (-128 | octave);
      kp.octave = (kp.octave & ~255) | ((octave + 1) & 255);
    }
  } else {
    sift.detectAndCompute(images.gray, mask, detected, described);
  }
  if (described.rows != static_cast<int>(detected.size())) {
    return InternalError("SIFT gave " + std::to_string(described.rows) +
                         " descriptors for " + std::to_string(detected.size()) +
                         " keypoints");
  }
  // The mask at the full resolution (OpenCV's runByPixelsMask rounding),
  // where SIFT did not take it.
  const bool check_mask = options.sift_first_octave == 0 && !mask.empty();
  auto in_mask = [&](const cv::KeyPoint& kp) {
    if (!check_mask) return true;
    const int u = static_cast<int>(kp.pt.x + 0.5f);
    const int v = static_cast<int>(kp.pt.y + 0.5f);
    return u >= 0 && v >= 0 && u < mask.cols && v < mask.rows &&
           mask.at<uint8_t>(v, u) != 0;
  };
  std::vector<int> order(detected.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return StrongerKeypoint(detected[a], detected[b]);
  });
  std::vector<int> rows;
  keypoints->clear();
  for (const int k : order) {
    if (static_cast<int>(rows.size()) >= options.max_num_features) break;
    const cv::KeyPoint& kp = detected[k];
    if (!in_mask(kp)) continue;
    const float d =
        DepthAt(images.depth, kp.pt.x, kp.pt.y, options.depth_radius);
    if (!IsValidDepth(d)) continue;
    rows.push_back(k);
    keypoints->push_back(
        ToKeypoint(kp, images.camera.Unproject<double>(kp.pt.x, kp.pt.y, d)));
  }
  cv::Mat ordered(static_cast<int>(rows.size()), described.cols,
                  described.type());
  for (size_t r = 0; r < rows.size(); ++r) {
    described.row(rows[r]).copyTo(ordered.row(static_cast<int>(r)));
  }
  *descriptors = ordered;
  return Status::Ok();
}

}  // namespace

const char* FeatureTypeName(FeatureType type) {
  return EnumToName(kFeatureTypeNames, type);
}

bool ParseFeatureType(const std::string& name, FeatureType* type) {
  return EnumFromName(kFeatureTypeNames, name, type);
}

bool FeatureOptions::Validate(std::string* error) const {
  if (max_num_features <= 0) {
    return ValidationError(error, "max_num_features", max_num_features,
                           "must be > 0");
  }
  if (sift_octave_layers < 1) {
    return ValidationError(error, "sift_octave_layers", sift_octave_layers,
                           "must be >= 1");
  }
  if (!(sift_contrast_threshold > 0.0)) {
    return ValidationError(error, "sift_contrast_threshold",
                           sift_contrast_threshold, "must be > 0");
  }
  if (!(sift_edge_threshold > 0.0)) {
    return ValidationError(error, "sift_edge_threshold", sift_edge_threshold,
                           "must be > 0");
  }
  if (!(sift_sigma > 0.0)) {
    return ValidationError(error, "sift_sigma", sift_sigma, "must be > 0");
  }
  if (sift_first_octave != -1 && sift_first_octave != 0) {
    return ValidationError(error, "sift_first_octave", sift_first_octave,
                           "must be -1 (doubled image) or 0");
  }
  if (!(sift_oversample == 0.0 || sift_oversample >= 1.0) ||
      !std::isfinite(sift_oversample)) {
    return ValidationError(error, "sift_oversample", sift_oversample,
                           "must be 0 (describe every key) or >= 1");
  }
  if (orb_num_levels < 1) {
    return ValidationError(error, "orb_num_levels", orb_num_levels,
                           "must be >= 1");
  }
  if (!(orb_scale_factor > 1.0)) {
    return ValidationError(error, "orb_scale_factor", orb_scale_factor,
                           "must be > 1");
  }
  if (orb_fast_threshold < 1) {
    return ValidationError(error, "orb_fast_threshold", orb_fast_threshold,
                           "must be >= 1");
  }
  if (!(orb_oversample >= 1.0)) {
    return ValidationError(error, "orb_oversample", orb_oversample,
                           "must be >= 1");
  }
  if (mask_margin < 0 || mask_margin > 64) {
    return ValidationError(error, "mask_margin", mask_margin,
                           "must be in [0, 64]");
  }
  if (depth_radius < 0 || depth_radius > 8) {
    return ValidationError(error, "depth_radius", depth_radius,
                           "must be in [0, 8]");
  }
  return true;
}

Status ExtractFeatures(const FrameImages& images, const FeatureOptions& options,
                       std::vector<Keypoint>* keypoints, cv::Mat* descriptors) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument("features." + error);
  if (images.gray.empty() || images.gray.type() != CV_8UC1 ||
      images.depth.size() != images.gray.size()) {
    return InvalidArgument(
        "ExtractFeatures needs preprocessed images (CV_8UC1 grey and "
        "CV_32FC1 depth of the same size)");
  }
  cv::Ptr<cv::Feature2D> detector;
  if (options.type == FeatureType::kSift) {
    const int budget =
        options.sift_oversample > 0.0
            ? static_cast<int>(
                  std::ceil(options.sift_oversample * options.max_num_features))
            : 0;
    detector = cv::SIFT::create(
        budget, options.sift_octave_layers, options.sift_contrast_threshold,
        options.sift_edge_threshold, options.sift_sigma);
  } else {
    const int wanted = static_cast<int>(
        std::ceil(options.orb_oversample * options.max_num_features));
    detector = cv::ORB::create(
        wanted, options.orb_scale_factor, options.orb_num_levels, 31, 0, 2,
        cv::ORB::HARRIS_SCORE, 31, options.orb_fast_threshold);
  }

  cv::Mat mask;
  if (!images.valid_mask.empty() && options.mask_margin > 0) {
    cv::erode(images.valid_mask, mask,
              cv::getStructuringElement(cv::MORPH_RECT,
                                        cv::Size(2 * options.mask_margin + 1,
                                                 2 * options.mask_margin + 1)),
              cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(255));
  } else {
    mask = images.valid_mask;
  }
  if (options.type == FeatureType::kSift) {
    return DetectAndDescribeSift(*detector, images, mask, options, keypoints,
                                 descriptors);
  }
  std::vector<cv::KeyPoint> detected;
  detector->detect(images.gray, detected, mask);
  std::sort(detected.begin(), detected.end(), StrongerKeypoint);

  std::vector<cv::KeyPoint> kept;
  std::vector<Vector3d> points;
  for (const cv::KeyPoint& kp : detected) {
    if (static_cast<int>(kept.size()) >= options.max_num_features) break;
    const float d =
        DepthAt(images.depth, kp.pt.x, kp.pt.y, options.depth_radius);
    if (!IsValidDepth(d)) continue;
    kept.push_back(kp);
    points.push_back(images.camera.Unproject<double>(kp.pt.x, kp.pt.y, d));
  }

  // compute() may drop keys it cannot describe (ORB near the border) and
  // reorders them (ORB groups by pyramid level); class_id carries each key's
  // position through it, and the output is put back into strength order.
  for (size_t k = 0; k < kept.size(); ++k) {
    kept[k].class_id = static_cast<int>(k);
  }
  cv::Mat described;
  std::vector<cv::KeyPoint> described_keys = kept;
  if (!described_keys.empty()) {
    detector->compute(images.gray, described_keys, described);
  }
  std::vector<int> row_of(kept.size(), -1);
  for (size_t r = 0; r < described_keys.size(); ++r) {
    const int id = described_keys[r].class_id;
    if (id < 0 || id >= static_cast<int>(kept.size()) || row_of[id] >= 0) {
      return InternalError("descriptor computation lost the keypoint ids");
    }
    row_of[id] = static_cast<int>(r);
  }
  keypoints->clear();
  keypoints->reserve(described_keys.size());
  cv::Mat ordered(static_cast<int>(described_keys.size()), described.cols,
                  described.type());
  for (size_t k = 0; k < kept.size(); ++k) {
    if (row_of[k] < 0) continue;
    described.row(row_of[k]).copyTo(
        ordered.row(static_cast<int>(keypoints->size())));
    keypoints->push_back(ToKeypoint(kept[k], points[k]));
  }
  *descriptors = ordered;
  return Status::Ok();
}

StatusOr<Frame> MakeFrame(const cv::Mat& color, const cv::Mat& depth,
                          const CameraIntrinsics& camera,
                          const FrameOptions& frame_options,
                          const FeatureOptions& feature_options) {
  // The Frame keeps neither pyramid: build none.
  FrameOptions options = frame_options;
  options.pyramid_levels = 1;
  StatusOr<FrameImages> images = PreprocessFrame(color, depth, camera, options);
  if (!images.ok()) return images.status();
  Frame frame;
  frame.camera = images->camera;
  BUNDLE_RETURN_IF_ERROR(ExtractFeatures(*images, feature_options,
                                         &frame.keypoints, &frame.descriptors));
  frame.dense = BuildDenseFrame(*images, frame_options.dense);
  return frame;
}

StatusOr<Frame> MakeFrame(const RgbdFrame& rgbd, const CameraIntrinsics& camera,
                          const FrameOptions& frame_options,
                          const FeatureOptions& feature_options) {
  StatusOr<Frame> frame =
      MakeFrame(rgbd.color, rgbd.depth, camera, frame_options, feature_options);
  if (!frame.ok()) {
    return Status(frame.status().code(),
                  "frame " + std::to_string(rgbd.info.index) + " (" +
                      rgbd.info.color_path + "): " + frame.status().message());
  }
  frame->id = rgbd.info.index;
  frame->timestamp = rgbd.info.timestamp;
  frame->depth_timestamp = rgbd.info.depth_timestamp;
  frame->world_from_cam_gt = rgbd.info.world_from_cam_gt;
  return frame;
}

}  // namespace bundle
