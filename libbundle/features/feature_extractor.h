// Keypoint detection and description (SIFT by default, ORB) through OpenCV,
// lifted to 3-D with the filtered depth of FrameImages.
//
// Determinism: OpenCV's detectors run internally parallel and may emit
// keypoints in a thread-dependent order; ExtractFeatures sorts them by
// (response desc, y, x, size, angle, octave) before keeping the best, so the
// same image always gives the same keypoints in the same order, on any
// thread count.
#ifndef LIBBUNDLE_FEATURES_FEATURE_EXTRACTOR_H_
#define LIBBUNDLE_FEATURES_FEATURE_EXTRACTOR_H_

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "libbundle/frames/frame.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/enum_names.h"
#include "libbundle/util/status.h"

namespace bundle {

enum class FeatureType { kSift, kOrb };

inline constexpr EnumName<FeatureType> kFeatureTypeNames[] = {
    {FeatureType::kSift, "sift"}, {FeatureType::kOrb, "orb"}};

// "sift" / "orb"; ParseFeatureType returns false on anything else.
const char* FeatureTypeName(FeatureType type);
bool ParseFeatureType(const std::string& name, FeatureType* type);

struct FeatureOptions {
  FeatureType type = FeatureType::kSift;
  // Keypoints kept per frame after dropping those without depth, strongest
  // response first (BundleFusion: 1024 SIFT keys).
  int max_num_features = 1024;
  // SIFT (Lowe 2004; OpenCV's defaults).
  int sift_octave_layers = 3;
  double sift_contrast_threshold = 0.04;
  double sift_edge_threshold = 10.0;
  double sift_sigma = 1.6;
  // First octave of the SIFT scale space: -1 = the image upsampled 2x (Lowe;
  // OpenCV always does this), 0 = the image at its own resolution, which
  // builds a quarter of the pyramid and finds no keys below ~1.6 px scale.
  // Octave 0 detects and describes on the image halved (area average) with
  // OpenCV's doubled first octave: the same scale space up to the halving's
  // rounding, keys mapped back to full-resolution pixels and octaves.
  int sift_first_octave = 0;
  // Only the strongest ceil(sift_oversample * max_num_features) detections
  // (by response, before the mask and depth checks) get descriptors; the
  // other keys are dropped before OpenCV describes them. 0 = describe every
  // detection. The result equals describing all whenever the kept keys lie
  // among those strongest ones.
  double sift_oversample = 2.0;
  // ORB (Rublee et al. 2011). The detector is asked for
  // orb_oversample * max_num_features keys so that enough survive the depth
  // check.
  int orb_num_levels = 8;
  double orb_scale_factor = 1.2;
  int orb_fast_threshold = 20;
  double orb_oversample = 2.0;
  // Keys whose depth (at the nearest pixel of the filtered depth) is not
  // valid are dropped. Depth is read as the median of the valid depths in a
  // (2 * depth_radius + 1)^2 window, or dropped when the centre is invalid.
  int depth_radius = 0;  // pixels
  // Keys are detected only this far inside FrameImages::valid_mask (the
  // part of the undistorted image that shows the sensor's pixels), pixels.
  int mask_margin = 8;

  // The message names the key relative to this struct, e.g.
  // "max_num_features = 0; must be > 0" (features.* in a config).
  bool Validate(std::string* error) const;
};

// Detects, keeps the best keys with valid depth and describes them.
// `keypoints` and `descriptors` (one row per keypoint) are replaced.
Status ExtractFeatures(const FrameImages& images, const FeatureOptions& options,
                       std::vector<Keypoint>* keypoints, cv::Mat* descriptors);

// The whole per-frame front end: PreprocessFrame, ExtractFeatures and
// BuildDenseFrame. The full-resolution images are dropped on return.
StatusOr<Frame> MakeFrame(const cv::Mat& color, const cv::Mat& depth,
                          const CameraIntrinsics& camera,
                          const FrameOptions& frame_options,
                          const FeatureOptions& feature_options);

// The same for a frame read from a sequence: also sets id (info.index),
// timestamp and ground truth. Errors name the frame.
StatusOr<Frame> MakeFrame(const RgbdFrame& rgbd, const CameraIntrinsics& camera,
                          const FrameOptions& frame_options,
                          const FeatureOptions& feature_options);

}  // namespace bundle

#endif  // LIBBUNDLE_FEATURES_FEATURE_EXTRACTOR_H_
