#include "libbundle/io/bundle_problem_io.h"

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "libbundle/geometry/pose_manifold.h"
#include "libbundle/util/byte_io.h"
#include "libbundle/util/file_util.h"

namespace bundle {
namespace {

constexpr char kMagic[8] = {'B', 'N', 'D', 'L', 'P', 'R', 'O', 'B'};
constexpr char kEnd[4] = {'E', 'N', 'D', '.'};
constexpr uint32_t kVersion = 3;

uint32_t LossCode(LossType type) { return static_cast<uint32_t>(type); }

}  // namespace

std::string SerializeBundleProblem(const BundleProblem& problem) {
  ByteWriter w;
  w.Bytes(kMagic, 8);
  w.Le<uint32_t>(kVersion);
  w.Le<uint32_t>(static_cast<uint32_t>(problem.NumPoses()));
  for (int i = 0; i < problem.NumPoses(); ++i) {
    std::array<double, kPoseParameterSize> parameters;
    problem.pose(i).ToParameters(parameters.data());
    for (double v : parameters) w.F64(v);
    w.Le<uint8_t>(problem.IsConstant(i) ? 1 : 0);
  }
  const BundleTermOptions& terms = problem.terms();
  w.F64(terms.sparse_weight);
  w.F64(terms.depth_weight);
  w.F64(terms.color_weight);
  for (const RobustLoss* loss :
       {&terms.sparse_loss, &terms.depth_loss, &terms.color_loss}) {
    w.Le<uint32_t>(LossCode(loss->type));
    w.F64(loss->scale);
  }
  w.F64(terms.dense.max_distance);
  w.F64(terms.dense.min_normal_dot);
  w.F64(terms.dense.max_depth_difference);
  w.Le<int32_t>(terms.dense_pixel_stride);
  w.Le<uint8_t>(terms.sparse_noise_aware ? 1 : 0);
  w.F64(terms.sparse_noise.axial_sigma_at_1m);
  w.F64(terms.sparse_noise.lateral_sigma_at_1m);
  w.F64(terms.sparse_noise.min_sigma);
  w.Le<uint8_t>(terms.normalize_terms ? 1 : 0);
  w.Le<uint8_t>(static_cast<uint8_t>(terms.dense.photometric_signal));
  w.Le<uint64_t>(problem.sparse().size());
  for (const SparseCorrespondence& c : problem.sparse()) {
    w.Le<int32_t>(c.frame_i);
    w.Le<int32_t>(c.frame_j);
    for (int k = 0; k < 3; ++k) w.F64(c.point_in_cam_i[k]);
    for (int k = 0; k < 3; ++k) w.F64(c.point_in_cam_j[k]);
  }
  w.Le<uint32_t>(static_cast<uint32_t>(problem.dense_frames().size()));
  for (const DenseFrame& f : problem.dense_frames()) {
    w.Le<int32_t>(f.width);
    w.Le<int32_t>(f.height);
    w.Le<uint32_t>(static_cast<uint32_t>(f.camera.name.size()));
    w.Bytes(f.camera.name.data(), f.camera.name.size());
    w.Le<int32_t>(f.camera.width);
    w.Le<int32_t>(f.camera.height);
    for (double v :
         {f.camera.fx, f.camera.fy, f.camera.cx, f.camera.cy, f.camera.k1,
          f.camera.k2, f.camera.p1, f.camera.p2, f.camera.k3}) {
      w.F64(v);
    }
    const uint8_t flags =
        (f.normals.empty() ? 0 : 1) | (f.intensity.empty() ? 0 : 2) |
        (f.gradient_u.empty() ? 0 : 4) | (f.gradient_v.empty() ? 0 : 8);
    w.Le<uint8_t>(flags);
    for (float v : f.depth) w.F32(v);
    for (const Vector3f& n : f.normals) {
      for (int k = 0; k < 3; ++k) w.F32(n[k]);
    }
    for (float v : f.intensity) w.F32(v);
    for (float v : f.gradient_u) w.F32(v);
    for (float v : f.gradient_v) w.F32(v);
  }
  w.Le<uint64_t>(problem.dense_pairs().size());
  for (const DensePair& p : problem.dense_pairs()) {
    w.Le<int32_t>(p.frame_i);
    w.Le<int32_t>(p.frame_j);
    w.F64(p.color_gain);
  }
  w.Bytes(kEnd, 4);
  return w.Take();
}

StatusOr<BundleProblem> DeserializeBundleProblem(const std::string& bytes,
                                                 const std::string& source) {
  ByteReader r(bytes, source);
  std::string magic;
  BUNDLE_RETURN_IF_ERROR(r.Bytes("magic", 8, &magic));
  if (magic != std::string(kMagic, 8)) {
    return DataError(source +
                     ": not a bundle problem file (magic is not "
                     "BNDLPROB)");
  }
  uint32_t version = 0;
  BUNDLE_RETURN_IF_ERROR(r.Le("version", &version));
  if (version < 1 || version > kVersion) {
    return DataError(source + ": version " + std::to_string(version) +
                     " not supported (this build reads versions 1 to " +
                     std::to_string(kVersion) + ")");
  }
  BundleProblem problem;
  uint32_t num_poses = 0;
  BUNDLE_RETURN_IF_ERROR(r.Le("num_poses", &num_poses));
  BUNDLE_RETURN_IF_ERROR(r.Count("poses", num_poses, 57));
  for (uint32_t i = 0; i < num_poses; ++i) {
    const std::string what = "pose " + std::to_string(i);
    std::array<double, kPoseParameterSize> parameters;
    for (double& v : parameters) {
      BUNDLE_RETURN_IF_ERROR(r.F64(what, &v));
    }
    uint8_t constant = 0;
    BUNDLE_RETURN_IF_ERROR(r.Le(what + " constant flag", &constant));
    problem.AddPose(Pose3d::FromParameters(parameters.data()));
    problem.SetConstant(static_cast<int>(i), constant != 0);
  }
  BundleTermOptions& t = problem.terms();
  BUNDLE_RETURN_IF_ERROR(r.F64("sparse_weight", &t.sparse_weight));
  BUNDLE_RETURN_IF_ERROR(r.F64("depth_weight", &t.depth_weight));
  BUNDLE_RETURN_IF_ERROR(r.F64("color_weight", &t.color_weight));
  for (RobustLoss* loss : {&t.sparse_loss, &t.depth_loss, &t.color_loss}) {
    uint32_t code = 0;
    BUNDLE_RETURN_IF_ERROR(r.Le("loss type", &code));
    if (code > 3)
      return r.Error("loss type " + std::to_string(code) + " unknown");
    loss->type = static_cast<LossType>(code);
    BUNDLE_RETURN_IF_ERROR(r.F64("loss scale", &loss->scale));
  }
  BUNDLE_RETURN_IF_ERROR(r.F64("dense max_distance", &t.dense.max_distance));
  BUNDLE_RETURN_IF_ERROR(
      r.F64("dense min_normal_dot", &t.dense.min_normal_dot));
  BUNDLE_RETURN_IF_ERROR(
      r.F64("dense max_depth_difference", &t.dense.max_depth_difference));
  int32_t stride = 1;
  BUNDLE_RETURN_IF_ERROR(r.Le("dense_pixel_stride", &stride));
  t.dense_pixel_stride = stride;
  if (version >= 2) {
    uint8_t flag = 0;
    BUNDLE_RETURN_IF_ERROR(r.Le("sparse_noise_aware", &flag));
    t.sparse_noise_aware = flag != 0;
    BUNDLE_RETURN_IF_ERROR(r.F64("sparse_noise axial_sigma_at_1m",
                                 &t.sparse_noise.axial_sigma_at_1m));
    BUNDLE_RETURN_IF_ERROR(r.F64("sparse_noise lateral_sigma_at_1m",
                                 &t.sparse_noise.lateral_sigma_at_1m));
    BUNDLE_RETURN_IF_ERROR(
        r.F64("sparse_noise min_sigma", &t.sparse_noise.min_sigma));
    BUNDLE_RETURN_IF_ERROR(r.Le("normalize_terms", &flag));
    t.normalize_terms = flag != 0;
  }
  // Before version 3 the colour term compared gradient magnitudes, without
  // gain compensation.
  t.dense.photometric_signal = PhotometricSignal::kGradientMagnitude;
  if (version >= 3) {
    uint8_t code = 0;
    BUNDLE_RETURN_IF_ERROR(r.Le("dense photometric_signal", &code));
    if (code > static_cast<uint8_t>(PhotometricSignal::kGradientMagnitude)) {
      return r.Error("dense photometric_signal " + std::to_string(code) +
                     " unknown");
    }
    t.dense.photometric_signal = static_cast<PhotometricSignal>(code);
  }
  uint64_t num_sparse = 0;
  BUNDLE_RETURN_IF_ERROR(r.Le("num_sparse", &num_sparse));
  BUNDLE_RETURN_IF_ERROR(r.Count("sparse correspondences", num_sparse, 56));
  problem.sparse().resize(num_sparse);
  for (uint64_t k = 0; k < num_sparse; ++k) {
    const std::string what = "sparse correspondence " + std::to_string(k);
    SparseCorrespondence& c = problem.sparse()[k];
    BUNDLE_RETURN_IF_ERROR(r.Le(what, &c.frame_i));
    BUNDLE_RETURN_IF_ERROR(r.Le(what, &c.frame_j));
    for (int d = 0; d < 3; ++d) {
      BUNDLE_RETURN_IF_ERROR(r.F64(what, &c.point_in_cam_i[d]));
    }
    for (int d = 0; d < 3; ++d) {
      BUNDLE_RETURN_IF_ERROR(r.F64(what, &c.point_in_cam_j[d]));
    }
  }
  uint32_t num_frames = 0;
  BUNDLE_RETURN_IF_ERROR(r.Le("num_dense_frames", &num_frames));
  BUNDLE_RETURN_IF_ERROR(r.Count("dense frames", num_frames, 93));
  problem.dense_frames().resize(num_frames);
  for (uint32_t k = 0; k < num_frames; ++k) {
    const std::string what = "dense frame " + std::to_string(k);
    DenseFrame& f = problem.dense_frames()[k];
    int32_t width = 0;
    int32_t height = 0;
    BUNDLE_RETURN_IF_ERROR(r.Le(what + " width", &width));
    BUNDLE_RETURN_IF_ERROR(r.Le(what + " height", &height));
    if (width <= 0 || height <= 0 || width > 65536 || height > 65536) {
      return r.Error(what + " size " + std::to_string(width) + "x" +
                     std::to_string(height) + " invalid");
    }
    f.width = width;
    f.height = height;
    uint32_t name_size = 0;
    BUNDLE_RETURN_IF_ERROR(r.Le(what + " camera name length", &name_size));
    BUNDLE_RETURN_IF_ERROR(
        r.Bytes(what + " camera name", name_size, &f.camera.name));
    BUNDLE_RETURN_IF_ERROR(r.Le(what + " camera width", &f.camera.width));
    BUNDLE_RETURN_IF_ERROR(r.Le(what + " camera height", &f.camera.height));
    for (double* v :
         {&f.camera.fx, &f.camera.fy, &f.camera.cx, &f.camera.cy, &f.camera.k1,
          &f.camera.k2, &f.camera.p1, &f.camera.p2, &f.camera.k3}) {
      BUNDLE_RETURN_IF_ERROR(r.F64(what + " camera", v));
    }
    uint8_t flags = 0;
    BUNDLE_RETURN_IF_ERROR(r.Le(what + " channel flags", &flags));
    const size_t n = static_cast<size_t>(width) * height;
    BUNDLE_RETURN_IF_ERROR(r.Need(4 * n, what + " depth"));
    f.depth.resize(n);
    for (float& v : f.depth) BUNDLE_RETURN_IF_ERROR(r.F32(what + " depth", &v));
    if (flags & 1) {
      BUNDLE_RETURN_IF_ERROR(r.Need(12 * n, what + " normals"));
      f.normals.resize(n);
      for (Vector3f& normal : f.normals) {
        for (int d = 0; d < 3; ++d) {
          BUNDLE_RETURN_IF_ERROR(r.F32(what + " normals", &normal[d]));
        }
      }
    }
    const std::pair<uint8_t, std::vector<float>*> channels[] = {
        {2, &f.intensity}, {4, &f.gradient_u}, {8, &f.gradient_v}};
    for (const auto& [flag, channel] : channels) {
      if (!(flags & flag)) continue;
      BUNDLE_RETURN_IF_ERROR(r.Need(4 * n, what + " channel"));
      channel->resize(n);
      for (float& v : *channel) {
        BUNDLE_RETURN_IF_ERROR(r.F32(what + " channel", &v));
      }
    }
  }
  uint64_t num_pairs = 0;
  BUNDLE_RETURN_IF_ERROR(r.Le("num_dense_pairs", &num_pairs));
  BUNDLE_RETURN_IF_ERROR(
      r.Count("dense pairs", num_pairs, version >= 3 ? 16 : 8));
  problem.dense_pairs().resize(num_pairs);
  for (uint64_t k = 0; k < num_pairs; ++k) {
    const std::string what = "dense pair " + std::to_string(k);
    DensePair& pair = problem.dense_pairs()[k];
    BUNDLE_RETURN_IF_ERROR(r.Le(what, &pair.frame_i));
    BUNDLE_RETURN_IF_ERROR(r.Le(what, &pair.frame_j));
    if (version >= 3) {
      BUNDLE_RETURN_IF_ERROR(r.F64(what + " color_gain", &pair.color_gain));
    }
  }
  std::string end;
  BUNDLE_RETURN_IF_ERROR(r.Bytes("end marker", 4, &end));
  if (end != std::string(kEnd, 4)) {
    return r.Error("end marker is not 'END.' (corrupt file)");
  }
  if (!r.AtEnd()) {
    return r.Error("trailing bytes after the end marker");
  }
  BUNDLE_RETURN_IF_ERROR(problem.CheckConsistency());
  return problem;
}

Status WriteBundleProblem(const std::string& path,
                          const BundleProblem& problem) {
  return WriteFileAtomically(path, SerializeBundleProblem(problem));
}

StatusOr<BundleProblem> ReadBundleProblem(const std::string& path) {
  StatusOr<std::string> bytes = ReadFileToString(path);
  if (!bytes.ok()) return bytes.status();
  return DeserializeBundleProblem(*bytes, path);
}

}  // namespace bundle
