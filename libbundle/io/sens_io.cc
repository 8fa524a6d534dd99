#include "libbundle/io/sens_io.h"

#include <zlib.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <vector>

#include <Eigen/SVD>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "libbundle/io/image_io.h"
#include "libbundle/io/internal/readers.h"
#include "libbundle/util/byte_io.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

constexpr uint32_t kSensVersion = 4;
constexpr double kFrameRate = 30.0;  // when the file has no usable times

enum ColorCompression : int32_t {
  kColorRaw = 0,
  kColorPng = 1,
  kColorJpeg = 2
};
enum DepthCompression : int32_t { kDepthRaw = 0, kDepthZlib = 1 };

using Matrix4f = std::array<float, 16>;  // row-major

struct SensHeader {
  std::string sensor_name;
  Matrix4f color_intrinsic{}, color_extrinsic{}, depth_intrinsic{},
      depth_extrinsic{};
  int32_t color_compression = kColorJpeg;
  int32_t depth_compression = kDepthZlib;
  uint32_t color_width = 0, color_height = 0;
  uint32_t depth_width = 0, depth_height = 0;
  float depth_shift = 1000.0f;
  uint64_t num_frames = 0;
};

struct SensFrameData {
  uint64_t color_offset = 0;  // byte offset of the colour data
  uint64_t color_bytes = 0;
  uint64_t depth_offset = 0;
  uint64_t depth_bytes = 0;
};

// Reads little-endian values (the encoding of libbundle/util/byte_io.h) from
// a stream, tracking the byte offset so a short read can say where the file
// ends. A stream rather than a ByteReader over the bytes: a .sens file can
// be larger than memory, and its frames are skipped here and read on demand.
class BinaryReader {
 public:
  BinaryReader(std::istream* in, std::string path, uint64_t file_size)
      : in_(in), path_(std::move(path)), file_size_(file_size) {}

  template <typename T>
  Status Read(T* value, const std::string& what) {
    char bytes[sizeof(T)];
    BUNDLE_RETURN_IF_ERROR(ReadBytes(bytes, sizeof(T), what));
    *value = DecodeLe<T>(bytes);
    return Status::Ok();
  }
  Status Read(float* value, const std::string& what) {
    uint32_t bits = 0;
    BUNDLE_RETURN_IF_ERROR(Read(&bits, what));
    std::memcpy(value, &bits, 4);
    return Status::Ok();
  }
  // Row-major, one read of all 64 bytes.
  Status Read(Matrix4f* matrix, const std::string& what) {
    char bytes[sizeof(Matrix4f)];
    BUNDLE_RETURN_IF_ERROR(ReadBytes(bytes, sizeof(bytes), what));
    for (size_t k = 0; k < matrix->size(); ++k) {
      const uint32_t bits = DecodeLe<uint32_t>(bytes + 4 * k);
      std::memcpy(&(*matrix)[k], &bits, 4);
    }
    return Status::Ok();
  }

  Status ReadBytes(char* data, uint64_t size, const std::string& what) {
    BUNDLE_RETURN_IF_ERROR(Require(size, what));
    in_->read(data, static_cast<std::streamsize>(size));
    if (!*in_)
      return IoError(path_ + ": read failed at byte offset " +
                     std::to_string(offset_) + " (" + what + ")");
    offset_ += size;
    return Status::Ok();
  }

  Status Skip(uint64_t size, const std::string& what) {
    BUNDLE_RETURN_IF_ERROR(Require(size, what));
    offset_ += size;
    in_->seekg(static_cast<std::streamoff>(offset_));
    return Status::Ok();
  }

  uint64_t offset() const { return offset_; }

 private:
  Status Require(uint64_t size, const std::string& what) const {
    if (size > file_size_ || offset_ > file_size_ - size) {
      return DataError(path_ + ": truncated at byte offset " +
                       std::to_string(file_size_) + ": " + what + " needs " +
                       std::to_string(size) + " bytes at offset " +
                       std::to_string(offset_));
    }
    return Status::Ok();
  }

  std::istream* in_;
  std::string path_;
  uint64_t file_size_;
  uint64_t offset_ = 0;
};

bool AllFinite(const Matrix4f& m) {
  for (float v : m) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

CameraIntrinsics CameraFromMatrix(const Matrix4f& k, uint32_t width,
                                  uint32_t height, const std::string& name) {
  CameraIntrinsics camera;
  camera.name = name;
  camera.width = static_cast<int>(width);
  camera.height = static_cast<int>(height);
  camera.fx = k[0];
  camera.fy = k[5];
  camera.cx = k[2];
  camera.cy = k[6];
  camera.k1 = camera.k2 = camera.p1 = camera.p2 = camera.k3 = 0.0;
  return camera;
}

Matrix4f MatrixFromCamera(const CameraIntrinsics& camera) {
  Matrix4f k{};
  k[0] = static_cast<float>(camera.fx);
  k[2] = static_cast<float>(camera.cx);
  k[5] = static_cast<float>(camera.fy);
  k[6] = static_cast<float>(camera.cy);
  k[10] = 1.0f;
  k[15] = 1.0f;
  return k;
}

Matrix4f IdentityMatrix() {
  Matrix4f m{};
  m[0] = m[5] = m[10] = m[15] = 1.0f;
  return m;
}

StatusOr<Pose3d> PoseFromMatrix(const Matrix4f& m) {
  Eigen::Matrix4d matrix;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) matrix(r, c) = m[4 * r + c];
  }
  const Eigen::Matrix3d rotation = matrix.block<3, 3>(0, 0);
  if ((rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).norm() >
          1e-2 ||
      rotation.determinant() < 0.0) {
    return DataError("camera_to_world is not a rigid transform");
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return Pose3d(Eigen::Matrix3d(svd.matrixU() * svd.matrixV().transpose()),
                Eigen::Vector3d(matrix.block<3, 1>(0, 3)));
}

Matrix4f MatrixFromPose(const std::optional<Pose3d>& pose) {
  Matrix4f m;
  if (!pose) {
    m.fill(-std::numeric_limits<float>::infinity());
    return m;
  }
  const Eigen::Matrix4d matrix = pose->ToMatrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m[4 * r + c] = static_cast<float>(matrix(r, c));
  }
  return m;
}

class SensSequenceReader : public FrameListReader {
 public:
  SensSequenceReader(SequenceInfo info, std::vector<FrameInfo> frames,
                     SensHeader header, std::vector<SensFrameData> data)
      : FrameListReader(std::move(info), std::move(frames)),
        header_(std::move(header)),
        data_(std::move(data)) {}

 protected:
  Status ReadImages(const FrameInfo& frame, cv::Mat* color,
                    cv::Mat* depth) const override {
    const SensFrameData& data = data_[frame.index];
    // One stream per call keeps ReadFrame thread-safe.
    std::ifstream in(info_.path, std::ios::binary);
    if (!in) return IoError("cannot open '" + info_.path + "'");
    std::string color_bytes(data.color_bytes, '\0');
    std::string depth_bytes(data.depth_bytes, '\0');
    in.seekg(static_cast<std::streamoff>(data.color_offset));
    in.read(color_bytes.data(), static_cast<std::streamsize>(data.color_bytes));
    in.seekg(static_cast<std::streamoff>(data.depth_offset));
    in.read(depth_bytes.data(), static_cast<std::streamsize>(data.depth_bytes));
    if (!in) {
      return IoError(info_.path + ": read failed at byte offset " +
                     std::to_string(data.color_offset));
    }
    const std::string source = info_.path + " frame " +
                               std::to_string(frame.index) + " colour (byte " +
                               std::to_string(data.color_offset) + ")";
    cv::Mat bgr;
    if (header_.color_compression == kColorRaw) {
      const uint64_t expected =
          uint64_t{header_.color_width} * header_.color_height * 3;
      if (data.color_bytes != expected) {
        return DataError(source + ": raw colour has " +
                         std::to_string(data.color_bytes) +
                         " bytes; expected " + std::to_string(expected));
      }
      cv::Mat rgb(static_cast<int>(header_.color_height),
                  static_cast<int>(header_.color_width), CV_8UC3,
                  color_bytes.data());
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    } else {
      StatusOr<cv::Mat> decoded = DecodeColorImage(color_bytes, source);
      if (!decoded.ok()) return decoded.status();
      bgr = std::move(*decoded);
    }
    if (bgr.cols != static_cast<int>(header_.color_width) ||
        bgr.rows != static_cast<int>(header_.color_height)) {
      return DataError(source + ": image is " + std::to_string(bgr.cols) + "x" +
                       std::to_string(bgr.rows) + " but the header says " +
                       std::to_string(header_.color_width) + "x" +
                       std::to_string(header_.color_height));
    }
    // Depth.
    const std::string depth_source =
        info_.path + " frame " + std::to_string(frame.index) + " depth (byte " +
        std::to_string(data.depth_offset) + ")";
    const uint64_t raw_size =
        uint64_t{header_.depth_width} * header_.depth_height * 2;
    // Check the sizes before allocating: a corrupt header must not make us
    // allocate gigabytes. zlib expands by at most 1032:1 (its deflate limit).
    if (header_.depth_compression != kDepthZlib &&
        depth_bytes.size() != raw_size) {
      return DataError(depth_source + ": raw depth has " +
                       std::to_string(depth_bytes.size()) +
                       " bytes; expected " + std::to_string(raw_size));
    }
    if (header_.depth_compression == kDepthZlib &&
        raw_size > 1032 * static_cast<uint64_t>(depth_bytes.size()) + 64) {
      return DataError(depth_source + ": zlib data is corrupt (" +
                       std::to_string(depth_bytes.size()) +
                       " bytes cannot hold " + std::to_string(raw_size) +
                       " bytes of depth)");
    }
    cv::Mat raw(static_cast<int>(header_.depth_height),
                static_cast<int>(header_.depth_width), CV_16UC1);
    if (header_.depth_compression == kDepthZlib) {
      uLongf size = static_cast<uLongf>(raw_size);
      const int rc = uncompress(
          raw.data, &size, reinterpret_cast<const Bytef*>(depth_bytes.data()),
          static_cast<uLong>(depth_bytes.size()));
      if (rc != Z_OK || size != raw_size) {
        return DataError(depth_source + ": zlib data is corrupt (" +
                         (rc != Z_OK
                              ? std::string(zError(rc))
                              : std::to_string(size) + " bytes, " +
                                    "expected " + std::to_string(raw_size)) +
                         ")");
      }
    } else {
      std::memcpy(raw.data, depth_bytes.data(), raw_size);
    }
    DepthEncoding encoding;
    encoding.scale = info_.depth_scale;
    *depth = DepthFromRaw(raw, encoding);
    if (bgr.size() != depth->size()) {
      cv::resize(bgr, *color, depth->size(), 0, 0, cv::INTER_AREA);
    } else {
      *color = std::move(bgr);
    }
    return Status::Ok();
  }

 private:
  SensHeader header_;
  std::vector<SensFrameData> data_;
};

}  // namespace

namespace internal {

ReaderOr OpenSensSequence(const std::string& input,
                          const SequenceOptions& options) {
  std::string path = input;
  if (IsDirectory(input)) {
    std::vector<std::string> found;
    for (const std::string& name : ListFiles(input)) {
      if (EndsWith(ToLower(name), ".sens")) found.push_back(name);
    }
    if (found.size() != 1) {
      return DataError("folder '" + input + "' holds " +
                       std::to_string(found.size()) +
                       " .sens files; expected exactly one");
    }
    path = JoinPath(input, found[0]);
  }
  BUNDLE_RETURN_IF_ERROR(CheckReadableFile(path));
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return IoError("cannot open '" + path + "'");
  const uint64_t file_size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  BinaryReader reader(&in, path, file_size);

  SensHeader header;
  uint32_t version = 0;
  BUNDLE_RETURN_IF_ERROR(reader.Read(&version, "the version"));
  if (version != kSensVersion) {
    return DataError(path + ": .sens version " + std::to_string(version) +
                     "; only version 4 is supported");
  }
  uint64_t name_length = 0;
  BUNDLE_RETURN_IF_ERROR(reader.Read(&name_length, "the sensor name length"));
  if (name_length > 4096) {
    return DataError(path + ": sensor name length " +
                     std::to_string(name_length) +
                     " at byte offset 4 is "
                     "implausible; not a .sens file?");
  }
  header.sensor_name.resize(name_length);
  BUNDLE_RETURN_IF_ERROR(reader.ReadBytes(header.sensor_name.data(),
                                          name_length, "the sensor name"));
  BUNDLE_RETURN_IF_ERROR(
      reader.Read(&header.color_intrinsic, "the colour intrinsics"));
  BUNDLE_RETURN_IF_ERROR(
      reader.Read(&header.color_extrinsic, "the colour extrinsics"));
  BUNDLE_RETURN_IF_ERROR(
      reader.Read(&header.depth_intrinsic, "the depth intrinsics"));
  BUNDLE_RETURN_IF_ERROR(
      reader.Read(&header.depth_extrinsic, "the depth extrinsics"));
  BUNDLE_RETURN_IF_ERROR(
      reader.Read(&header.color_compression, "the colour compression"));
  BUNDLE_RETURN_IF_ERROR(
      reader.Read(&header.depth_compression, "the depth compression"));
  BUNDLE_RETURN_IF_ERROR(reader.Read(&header.color_width, "the colour width"));
  BUNDLE_RETURN_IF_ERROR(
      reader.Read(&header.color_height, "the colour height"));
  BUNDLE_RETURN_IF_ERROR(reader.Read(&header.depth_width, "the depth width"));
  BUNDLE_RETURN_IF_ERROR(reader.Read(&header.depth_height, "the depth height"));
  BUNDLE_RETURN_IF_ERROR(reader.Read(&header.depth_shift, "the depth shift"));
  BUNDLE_RETURN_IF_ERROR(reader.Read(&header.num_frames, "the frame count"));
  if (header.color_compression < kColorRaw ||
      header.color_compression > kColorJpeg) {
    return DataError(path + ": colour compression " +
                     std::to_string(header.color_compression) +
                     " unsupported; expected 0 (raw), 1 (PNG) or 2 (JPEG)");
  }
  if (header.depth_compression != kDepthRaw &&
      header.depth_compression != kDepthZlib) {
    return DataError(path + ": depth compression " +
                     std::to_string(header.depth_compression) +
                     " unsupported; expected 0 (raw) or 1 (zlib)");
  }
  if (header.color_width == 0 || header.color_height == 0 ||
      header.depth_width == 0 || header.depth_height == 0 ||
      header.color_width > 100000 || header.color_height > 100000 ||
      header.depth_width > 100000 || header.depth_height > 100000) {
    return DataError(path + ": implausible image sizes in the header");
  }
  if (!(header.depth_shift > 0.0f) || !std::isfinite(header.depth_shift)) {
    return DataError(path + ": depth shift " +
                     std::to_string(header.depth_shift) + "; must be > 0");
  }
  if (header.num_frames == 0) return DataError(path + ": no frames");

  SequenceInfo info;
  info.format = "sens";
  info.path = path;
  info.depth_scale = DepthScaleFor(options, header.depth_shift);
  std::vector<FrameInfo> frames;
  std::vector<SensFrameData> data;
  std::vector<std::optional<Pose3d>> poses;
  std::vector<uint64_t> timestamps;
  for (uint64_t i = 0; i < header.num_frames; ++i) {
    const std::string what = "frame " + std::to_string(i) + " of " +
                             std::to_string(header.num_frames);
    Matrix4f camera_to_world;
    uint64_t color_time = 0, depth_time = 0;
    SensFrameData frame_data;
    BUNDLE_RETURN_IF_ERROR(reader.Read(&camera_to_world, what + " pose"));
    BUNDLE_RETURN_IF_ERROR(reader.Read(&color_time, what + " timestamp"));
    BUNDLE_RETURN_IF_ERROR(reader.Read(&depth_time, what + " timestamp"));
    BUNDLE_RETURN_IF_ERROR(
        reader.Read(&frame_data.color_bytes, what + " size"));
    BUNDLE_RETURN_IF_ERROR(
        reader.Read(&frame_data.depth_bytes, what + " size"));
    frame_data.color_offset = reader.offset();
    BUNDLE_RETURN_IF_ERROR(
        reader.Skip(frame_data.color_bytes, what + " colour data"));
    frame_data.depth_offset = reader.offset();
    BUNDLE_RETURN_IF_ERROR(
        reader.Skip(frame_data.depth_bytes, what + " depth data"));
    std::optional<Pose3d> pose;
    if (AllFinite(camera_to_world)) {
      StatusOr<Pose3d> parsed = PoseFromMatrix(camera_to_world);
      if (!parsed.ok()) {
        return DataError(path + ": " + what + " (byte offset " +
                         std::to_string(frame_data.color_offset - 96) +
                         "): " + parsed.status().message());
      }
      pose = *parsed;
    }
    FrameInfo frame;
    frame.index = static_cast<int>(i);
    frame.color_path = frame.depth_path = path;
    frames.push_back(frame);
    data.push_back(frame_data);
    poses.push_back(pose);
    timestamps.push_back(color_time);
    timestamps.push_back(depth_time);
  }
  bool increasing = true;
  for (size_t i = 1; i < frames.size(); ++i) {
    if (!(timestamps[2 * i] > timestamps[2 * (i - 1)])) increasing = false;
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    if (increasing) {
      frames[i].timestamp = timestamps[2 * i] * 1e-6;
      frames[i].depth_timestamp = timestamps[2 * i + 1] * 1e-6;
    } else {
      frames[i].timestamp = frames[i].depth_timestamp = i / kFrameRate;
    }
  }
  info.timestamp_source = increasing
                              ? "the .sens frames (microseconds)"
                              : "none usable in the file: frame index / 30 Hz";

  const bool same_size = header.color_width == header.depth_width &&
                         header.color_height == header.depth_height;
  const CameraIntrinsics camera =
      same_size ? CameraFromMatrix(header.color_intrinsic, header.color_width,
                                   header.color_height, path)
                : CameraFromMatrix(header.depth_intrinsic, header.depth_width,
                                   header.depth_height, path);
  std::string error;
  if (!camera.Validate(&error)) {
    return DataError(path + ": header intrinsics: " + error);
  }
  const std::string reason =
      same_size ? "from the .sens header (colour intrinsics)"
                : "from the .sens header (depth intrinsics; colour " +
                      std::to_string(header.color_width) + "x" +
                      std::to_string(header.color_height) +
                      " is resized to the depth size " +
                      std::to_string(header.depth_width) + "x" +
                      std::to_string(header.depth_height) + ")";
  BUNDLE_RETURN_IF_ERROR(ChooseCamera(options, &camera, reason, &info));
  if (!options.groundtruth.empty()) {
    BUNDLE_RETURN_IF_ERROR(AttachGroundTruthFile("", options, &frames, &info));
  } else {
    Trajectory trajectory;
    for (size_t i = 0; i < frames.size(); ++i) {
      if (!poses[i]) continue;
      StampedPose pose;
      pose.timestamp = frames[i].timestamp;
      pose.world_from_cam = *poses[i];
      trajectory.push_back(pose);
    }
    if (trajectory.empty()) {
      info.num_gt_missing = static_cast<int>(frames.size());
    } else {
      BUNDLE_RETURN_IF_ERROR(AttachGroundTruth(
          trajectory, path + " (frame poses)", options, &frames, &info));
    }
  }
  return std::unique_ptr<SequenceReader>(new SensSequenceReader(
      std::move(info), std::move(frames), std::move(header), std::move(data)));
}

}  // namespace internal

bool SensWriteOptions::Validate(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (color_compression != "jpeg" && color_compression != "png") {
    return fail("sens.color_compression = '" + color_compression +
                "'; must be jpeg or png");
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) {
    return fail("sens.jpeg_quality = " + std::to_string(jpeg_quality) +
                "; must be in [1, 100]");
  }
  if (!(depth_shift > 0.0) || !std::isfinite(depth_shift)) {
    return fail("sens.depth_shift = " + FormatDouble(depth_shift) +
                "; must be > 0 and finite");
  }
  return true;
}

Status WriteSens(const std::string& path, const SequenceReader& sequence,
                 const SensWriteOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  const CameraIntrinsics& camera = sequence.info().camera;
  if (camera.HasDistortion() && !options.drop_distortion) {
    return InvalidArgument("sens.drop_distortion = false but camera '" +
                           camera.name +
                           "' has distortion, which a .sens file cannot hold");
  }
  if (sequence.NumFrames() == 0) {
    return InvalidArgument("cannot write '" + path + "': no frames");
  }
  return WriteFileAtomically(path, [&](std::ostream& out) -> Status {
    // Little-endian (byte_io.h), one record at a time: the header, then per
    // frame its fixed fields followed by the image data.
    auto put = [&out](const ByteWriter& record) {
      out.write(record.bytes().data(),
                static_cast<std::streamsize>(record.bytes().size()));
    };
    auto put_matrix = [](const Matrix4f& m, ByteWriter* w) {
      for (float v : m) w->F32(v);
    };
    ByteWriter header;
    header.Le<uint32_t>(kSensVersion);
    header.Le<uint64_t>(options.sensor_name.size());
    header.Bytes(options.sensor_name.data(), options.sensor_name.size());
    const Matrix4f k = MatrixFromCamera(camera);
    put_matrix(k, &header);
    put_matrix(IdentityMatrix(), &header);
    put_matrix(k, &header);
    put_matrix(IdentityMatrix(), &header);
    header.Le<int32_t>(options.color_compression == "jpeg" ? kColorJpeg
                                                           : kColorPng);
    header.Le<int32_t>(kDepthZlib);
    const uint32_t width = static_cast<uint32_t>(camera.width);
    const uint32_t height = static_cast<uint32_t>(camera.height);
    header.Le<uint32_t>(width);
    header.Le<uint32_t>(height);
    header.Le<uint32_t>(width);
    header.Le<uint32_t>(height);
    header.F32(static_cast<float>(options.depth_shift));
    header.Le<uint64_t>(static_cast<uint64_t>(sequence.NumFrames()));
    put(header);
    const std::vector<int> params =
        options.color_compression == "jpeg"
            ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality}
            : std::vector<int>{};
    const std::string ext =
        options.color_compression == "jpeg" ? ".jpg" : ".png";
    for (int i = 0; i < sequence.NumFrames(); ++i) {
      StatusOr<RgbdFrame> frame = sequence.ReadFrame(i);
      if (!frame.ok()) return frame.status();
      const double t = frame->info.timestamp;
      const double t_depth = frame->info.depth_timestamp;
      if (!(t >= 0.0) || !(t_depth >= 0.0) || t > 1.8e13 || t_depth > 1.8e13) {
        return InvalidArgument("frame " + std::to_string(i) + ": timestamp " +
                               FormatDouble(t) +
                               " cannot be stored as microseconds");
      }
      std::vector<unsigned char> color;
      if (!cv::imencode(ext, frame->color, color, params)) {
        return IoError("frame " + std::to_string(i) +
                       ": could not encode the colour image");
      }
      StatusOr<cv::Mat> raw = DepthToRaw(frame->depth, options.depth_shift);
      if (!raw.ok()) {
        return Status(raw.status().code(), "frame " + std::to_string(i) + ": " +
                                               raw.status().message());
      }
      const uLong raw_size = static_cast<uLong>(raw->total() * 2);
      std::vector<Bytef> depth(compressBound(raw_size));
      uLongf depth_size = static_cast<uLongf>(depth.size());
      if (compress2(depth.data(), &depth_size, raw->data, raw_size,
                    Z_DEFAULT_COMPRESSION) != Z_OK) {
        return InternalError("frame " + std::to_string(i) +
                             ": zlib compression failed");
      }
      ByteWriter record;
      put_matrix(MatrixFromPose(frame->info.world_from_cam_gt), &record);
      record.Le<uint64_t>(static_cast<uint64_t>(std::llround(t * 1e6)));
      record.Le<uint64_t>(static_cast<uint64_t>(std::llround(t_depth * 1e6)));
      record.Le<uint64_t>(color.size());
      record.Le<uint64_t>(depth_size);
      put(record);
      out.write(reinterpret_cast<const char*>(color.data()),
                static_cast<std::streamsize>(color.size()));
      out.write(reinterpret_cast<const char*>(depth.data()),
                static_cast<std::streamsize>(depth_size));
      if (!out) return IoError("writing '" + path + "' failed");
    }
    ByteWriter imu;
    imu.Le<uint64_t>(0);  // no IMU frames
    put(imu);
    return Status::Ok();
  });
}

}  // namespace bundle
