// The file of a BundleProblem (libbundle/bundling/problem/bundle_problem.h):
// what `bundlekit reconstruct --save-problem` writes (global_problem.bin)
// and `bundlekit solve` / `compare` read. All little-endian (the byte reader
// and writer of libbundle/util/byte_io.h), doubles and floats as IEEE-754 bit
// patterns, so a round trip is bit-exact:
//   char[8]  magic "BNDLPROB"
//   u32      version (= 3; versions 1 and 2, without the later fields, are
//            read too, their colour term as gradient magnitude without gain)
//   u32      num_poses;  per pose: f64[7] qx qy qz qw tx ty tz, u8 constant
//   terms:   f64 sparse_weight, depth_weight, colour_weight;
//            3 x (u32 loss type 0 l2 1 huber 2 cauchy 3 tukey, f64 scale)
//            for sparse, depth, colour; f64 dense max_distance,
//            min_normal_dot, max_depth_difference; i32 dense_pixel_stride;
//            v2: u8 sparse_noise_aware, f64 axial_sigma_at_1m,
//            lateral_sigma_at_1m, min_sigma, u8 normalize_terms;
//            v3: u8 photometric_signal (0 intensity, 1 gradient magnitude)
//   u64      num_sparse;  per: i32 frame_i, i32 frame_j, f64[3] point_in_cam_i,
//            f64[3] point_in_cam_j
//   u32      num_dense_frames (0 or num_poses);  per frame: i32 width,
//            i32 height; camera: u32 name length, name bytes, i32 width,
//            i32 height, f64 fx fy cx cy k1 k2 p1 p2 k3; u8 channel flags
//            (1 normals, 2 intensity, 4 gradient_u, 8 gradient_v);
//            f32[w*h] depth; then the flagged channels in that order
//            (normals as f32[3*w*h] x y z per pixel)
//   u64      num_dense_pairs;  per: i32 frame_i, i32 frame_j; v3: f64
//            color_gain
//   char[4]  end marker "END."
#ifndef LIBBUNDLE_IO_BUNDLE_PROBLEM_IO_H_
#define LIBBUNDLE_IO_BUNDLE_PROBLEM_IO_H_

#include <string>

#include "libbundle/bundling/problem/bundle_problem.h"
#include "libbundle/util/status.h"

namespace bundle {

// The bytes of the file.
std::string SerializeBundleProblem(const BundleProblem& problem);

// DataError naming `source`, the byte offset and the field for a short,
// foreign (magic), newer-version or corrupt file (an unknown enum code, bad
// sizes, no end marker or trailing bytes); then the problem's own
// CheckConsistency() (indices, dense frame count and sizes, term options).
StatusOr<BundleProblem> DeserializeBundleProblem(const std::string& bytes,
                                                 const std::string& source);

// Atomic write (temp file + rename) / read of the file at `path`.
Status WriteBundleProblem(const std::string& path,
                          const BundleProblem& problem);
StatusOr<BundleProblem> ReadBundleProblem(const std::string& path);

}  // namespace bundle

#endif  // LIBBUNDLE_IO_BUNDLE_PROBLEM_IO_H_
