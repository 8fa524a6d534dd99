// Procedural surface textures for the synthetic scenes.
//
// A material's colour is a pure function of the surface point (its object
// coordinates and its 2-D surface parametrisation, both in metres) and of the
// material's own seed, never of the view, so every camera sees the same colour
// at a point and the ground-truth mesh can carry it as vertex colours.
//
// Textures have structure at several scales (noise octaves, stripes, blobs,
// "posters" of coloured rectangles and discs) so that SIFT/ORB find keypoints;
// kPlain surfaces are deliberately weak-textured (a plain wall, a painted
// cabinet) to exercise the filters and the dense terms.
#ifndef LIBBUNDLE_SYNTH_TEXTURE_H_
#define LIBBUNDLE_SYNTH_TEXTURE_H_

#include <cstdint>
#include <string>

#include "libbundle/geometry/eigen_types.h"

namespace bundle {

enum class TextureType {
  kPlain,    // Uniform colour with a faint (1-2 %) low-frequency shading.
  kNoise,    // Value-noise octaves (fBm) between two colours.
  kStripes,  // Stripes along the surface's u axis, perturbed by noise (wood).
  kBlobs,    // Thresholded noise: blobs of a palette colour on a base colour.
  kPoster,   // Random rectangles and discs in a grid, over fine noise.
  kChecker,  // A checkerboard with noise, for calibration-like targets.
};

// "plain", "noise", ...
std::string TextureTypeName(TextureType type);

struct Material {
  TextureType type = TextureType::kNoise;
  // Base and secondary albedo, linear RGB in [0, 1].
  Vector3d color_a = Vector3d(0.7, 0.7, 0.7);
  Vector3d color_b = Vector3d(0.2, 0.2, 0.2);
  // Size of the coarsest structure (noise cell, stripe period, poster cell),
  // metres.
  double scale_m = 0.2;
  // Noise octaves; each halves the feature size. The finest should stay above
  // ~1 cm so that textures do not alias at the sensor's resolution.
  int octaves = 4;
  // Seed of this material's noise and palette.
  uint32_t seed = 1;
  // Shaded by the scene's lights (Lambertian + ambient). false: the albedo
  // as is, the same brightness for every orientation, as under uniform
  // diffuse light; solids of one unlit plain material then show no edges in
  // the colour image at all (the textureless segment of the half_plain
  // scene), while the depth still shows their geometry.
  bool lit = true;

  // Checks the ranges; messages name the key, e.g.
  // "material.scale_m = 0; must be > 0".
  bool Validate(std::string* error) const;
};

// Albedo (linear RGB in [0, 1]) of a material at a surface point.
//   uv:           surface parametrisation, metres (quad/box face axes,
//                 cylinder arc length and height, ...).
//   point_in_obj: the point in the primitive's object frame, metres.
Vector3d EvaluateMaterial(const Material& material, const Vector2d& uv,
                          const Vector3d& point_in_obj);

namespace internal {

// 64-bit integer hash (splitmix64 finaliser); the basis of every seeded,
// thread-independent random number in the synth module.
inline uint64_t Hash64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
inline uint64_t HashCombine(uint64_t a, uint64_t b) {
  return Hash64(a ^ (Hash64(b) + 0x632be59bd9b4e019ULL + (a << 6) + (a >> 2)));
}
// Uniform in [0, 1) from a hash.
inline double HashToUnit(uint64_t h) {
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// Smooth 3-D value noise in [0, 1] with unit cell size.
double ValueNoise3(const Vector3d& p, uint64_t seed);
// Sum of `octaves` value-noise octaves (frequency x2, amplitude x0.5 each),
// normalised to [0, 1]; `scale` is the coarsest cell size.
double FractalNoise3(const Vector3d& p, double scale, int octaves,
                     uint64_t seed);

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_SYNTH_TEXTURE_H_
