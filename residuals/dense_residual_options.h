// Options shared by the dense residuals (point-to-plane depth, photometric).
#ifndef RESIDUALS_DENSE_RESIDUAL_OPTIONS_H_
#define RESIDUALS_DENSE_RESIDUAL_OPTIONS_H_

#include <string>

#include "libbundle/util/enum_names.h"
#include "libbundle/util/string_util.h"

namespace bundle {

// The image the photometric residual compares (photometric_residual.h).
enum class PhotometricSignal {
  // Intensity (Park et al. 2017; Open3D's coloured ICP): the same in every
  // view of a Lambertian surface.
  kIntensity,
  // Intensity-gradient magnitude in pixel units (BundleFusion eq. 4):
  // invariant to brightness offsets, but it scales with the viewing
  // distance and angle (pixels per metre of surface), which pulls the poses
  // of views at different distances (measured: 2 mm ATE on exact synthetic
  // data started at the truth, intensity 0.24 mm).
  kGradientMagnitude,
};

inline constexpr EnumName<PhotometricSignal> kPhotometricSignalNames[] = {
    {PhotometricSignal::kIntensity, "intensity"},
    {PhotometricSignal::kGradientMagnitude, "gradient_magnitude"}};

inline const char* PhotometricSignalName(PhotometricSignal signal) {
  return EnumToName(kPhotometricSignalNames, signal);
}

inline bool ParsePhotometricSignal(const std::string& text,
                                   PhotometricSignal* signal) {
  return EnumFromName(kPhotometricSignalNames, text, signal);
}

struct DenseResidualOptions {
  // A pixel of frame j transformed into frame i is associated with i's
  // point only if they are closer than this (metres); otherwise the residual
  // is invalid (zero). BundleFusion's dense verify distance.
  double max_distance = 0.15;
  // ... and only if the cosine between the two normals is at least this.
  double min_normal_dot = 0.9;
  // Photometric: the projected depth must agree with i's depth at the
  // nearest pixel within this many metres (occlusion check); <= 0 disables.
  double max_depth_difference = 0.15;
  // Photometric: the compared image (BundleFusion's by default; the
  // refinement's default is the intensity, bundling_options.cc).
  PhotometricSignal photometric_signal = PhotometricSignal::kGradientMagnitude;

  bool Validate(std::string* error) const {
    auto fail = [&](const std::string& m) {
      if (error != nullptr) *error = m;
      return false;
    };
    if (!(max_distance > 0.0)) {
      return fail("dense.max_distance = " + FormatDouble(max_distance, 6) +
                  "; must be > 0");
    }
    if (!(min_normal_dot >= -1.0 && min_normal_dot <= 1.0)) {
      return fail("dense.min_normal_dot = " + FormatDouble(min_normal_dot, 6) +
                  "; must be in [-1, 1]");
    }
    if (!(max_depth_difference == max_depth_difference)) {
      return fail("dense.max_depth_difference = nan; must be a number");
    }
    return true;
  }
};

}  // namespace bundle

#endif  // RESIDUALS_DENSE_RESIDUAL_OPTIONS_H_
