#include "libbundle/io/image_io.h"

#include <cmath>
#include <filesystem>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "libbundle/util/file_util.h"

namespace bundle {
namespace {

enum class Codec { kPng, kJpeg, kOther };

Codec DetectCodec(const std::string& bytes) {
  static const char kPngSignature[] = "\x89PNG\r\n\x1a\n";
  if (bytes.size() >= 8 && bytes.compare(0, 8, kPngSignature, 8) == 0) {
    return Codec::kPng;
  }
  if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF &&
      static_cast<unsigned char>(bytes[1]) == 0xD8 &&
      static_cast<unsigned char>(bytes[2]) == 0xFF) {
    return Codec::kJpeg;
  }
  return Codec::kOther;
}

// libpng and libjpeg decode a truncated file with only a warning (the rest
// of the image grey or black), so truncation is checked on the bytes: a PNG
// ends with its IEND chunk, a JPEG with the EOI marker (trailing padding
// after EOI is tolerated, as decoders do).
Status CheckComplete(const std::string& bytes, Codec codec,
                     const std::string& source) {
  if (codec == Codec::kPng) {
    static const char kIend[] = "IEND\xae\x42\x60\x82";
    if (bytes.size() < 20 ||
        bytes.rfind(std::string(kIend, 8)) == std::string::npos) {
      return DataError(source + " is a truncated PNG (no IEND chunk; " +
                       std::to_string(bytes.size()) + " bytes)");
    }
  } else if (codec == Codec::kJpeg) {
    const std::string eoi("\xFF\xD9", 2);
    const size_t pos = bytes.rfind(eoi);
    if (pos == std::string::npos || bytes.size() - pos > 1024) {
      return DataError(source +
                       " is a truncated JPEG (no end-of-image "
                       "marker; " +
                       std::to_string(bytes.size()) + " bytes)");
    }
  }
  return Status::Ok();
}

StatusOr<std::string> ReadImageBytes(const std::string& path,
                                     const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return NotFound(what + " '" + path + "' does not exist");
  }
  StatusOr<std::string> bytes = ReadFileToString(path);
  if (!bytes.ok()) {
    // The message names the path ("'X' is a directory").
    return Status(bytes.status().code(), what + " " + bytes.status().message());
  }
  if (bytes->empty()) {
    return DataError(what + " '" + path + "' is empty");
  }
  return bytes;
}

// Decodes with cv::imdecode after the completeness check.
StatusOr<cv::Mat> Decode(const std::string& bytes, int flags,
                         const std::string& source) {
  const Codec codec = DetectCodec(bytes);
  BUNDLE_RETURN_IF_ERROR(CheckComplete(bytes, codec, source));
  cv::Mat image;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                         const_cast<char*>(bytes.data()));
    image = cv::imdecode(buffer, flags);
  } catch (const cv::Exception& e) {
    return DataError(source + " could not be decoded: " + e.what());
  }
  if (image.empty()) {
    return DataError(source +
                     " could not be decoded (corrupt or not a PNG/JPEG)");
  }
  return image;
}

const char* DepthName(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit";
    case CV_16U:
      return "16-bit";
    case CV_32F:
      return "32-bit float";
    default:
      return "non-8/16-bit";
  }
}

StatusOr<cv::Mat> ToBgr(const cv::Mat& image, const std::string& source) {
  if (image.depth() != CV_8U) {
    return DataError(source + " is " + DepthName(image.depth()) +
                     "; expected an 8-bit colour image");
  }
  cv::Mat bgr;
  switch (image.channels()) {
    case 3:
      return image;
    case 1:
      cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
      return bgr;
    case 4:
      cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
      return bgr;
    default:
      return DataError(source + " has " + std::to_string(image.channels()) +
                       " channels; expected 1, 3 or 4");
  }
}

Status EncodeAndWrite(const std::string& path, const cv::Mat& image,
                      const std::vector<int>& params) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) {
    return InvalidArgument("image path '" + path +
                           "' has no extension (.png, .jpg)");
  }
  std::vector<unsigned char> buffer;
  try {
    if (!cv::imencode(ext, image, buffer, params)) {
      return IoError("could not encode '" + path + "' as " + ext);
    }
  } catch (const cv::Exception& e) {
    return InvalidArgument("could not encode '" + path + "': " + e.what());
  }
  return WriteFileAtomically(
      path,
      std::string(reinterpret_cast<const char*>(buffer.data()), buffer.size()));
}

}  // namespace

bool DepthEncoding::Validate(std::string* error) const {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    if (error != nullptr) {
      *error =
          "depth_scale = " + std::to_string(scale) + "; must be > 0 and finite";
    }
    return false;
  }
  if (invalid_value < -1 || invalid_value > 65535) {
    if (error != nullptr) {
      *error = "depth_invalid_value = " + std::to_string(invalid_value) +
               "; must be -1 (none) or in [0, 65535]";
    }
    return false;
  }
  return true;
}

StatusOr<cv::Mat> ReadColorImage(const std::string& path) {
  StatusOr<std::string> bytes = ReadImageBytes(path, "colour image");
  if (!bytes.ok()) return bytes.status();
  const std::string source = "colour image '" + path + "'";
  StatusOr<cv::Mat> image = Decode(*bytes, cv::IMREAD_UNCHANGED, source);
  if (!image.ok()) return image.status();
  return ToBgr(*image, source);
}

StatusOr<cv::Mat> DecodeColorImage(const std::string& bytes,
                                   const std::string& source) {
  StatusOr<cv::Mat> image = Decode(bytes, cv::IMREAD_UNCHANGED, source);
  if (!image.ok()) return image.status();
  return ToBgr(*image, source);
}

StatusOr<cv::Mat> ReadDepthImage(const std::string& path,
                                 const DepthEncoding& encoding) {
  std::string error;
  if (!encoding.Validate(&error)) return InvalidArgument(error);
  StatusOr<std::string> bytes = ReadImageBytes(path, "depth image");
  if (!bytes.ok()) return bytes.status();
  const std::string source = "depth image '" + path + "'";
  if (DetectCodec(*bytes) != Codec::kPng) {
    return DataError(source + " is not a PNG; expected a 16-bit PNG");
  }
  StatusOr<cv::Mat> raw = Decode(*bytes, cv::IMREAD_UNCHANGED, source);
  if (!raw.ok()) return raw.status();
  if (raw->depth() != CV_16U) {
    return DataError(source + " is " + DepthName(raw->depth()) +
                     "; expected 16-bit PNG");
  }
  if (raw->channels() != 1) {
    return DataError(source + " has " + std::to_string(raw->channels()) +
                     " channels; expected a single-channel 16-bit PNG");
  }
  return DepthFromRaw(*raw, encoding);
}

cv::Mat DepthFromRaw(const cv::Mat& raw, const DepthEncoding& encoding) {
  CHECK_EQ(raw.type(), CV_16UC1);
  cv::Mat depth(raw.size(), CV_32FC1);
  const double inv_scale = 1.0 / encoding.scale;
  for (int y = 0; y < raw.rows; ++y) {
    const uint16_t* in = raw.ptr<uint16_t>(y);
    float* out = depth.ptr<float>(y);
    for (int x = 0; x < raw.cols; ++x) {
      const int value = in[x];
      out[x] = (value == 0 || value == encoding.invalid_value)
                   ? 0.0f
                   : static_cast<float>(value * inv_scale);
    }
  }
  return depth;
}

StatusOr<cv::Mat> DepthToRaw(const cv::Mat& depth, double scale) {
  if (depth.type() != CV_32FC1) {
    return InvalidArgument("depth image must be CV_32FC1 metres");
  }
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    return InvalidArgument("depth_scale = " + std::to_string(scale) +
                           "; must be > 0 and finite");
  }
  cv::Mat raw(depth.size(), CV_16UC1);
  for (int y = 0; y < depth.rows; ++y) {
    const float* in = depth.ptr<float>(y);
    uint16_t* out = raw.ptr<uint16_t>(y);
    for (int x = 0; x < depth.cols; ++x) {
      const double d = in[x];
      if (!(d > 0.0)) {
        out[x] = 0;
        continue;
      }
      const double value = std::round(d * scale);
      if (!(value <= 65535.0)) {
        return InvalidArgument("depth " + std::to_string(d) + " m at pixel (" +
                               std::to_string(x) + ", " + std::to_string(y) +
                               ") does not fit a 16-bit PNG at depth_scale " +
                               std::to_string(scale) + " (max " +
                               std::to_string(65535.0 / scale) + " m)");
      }
      out[x] = static_cast<uint16_t>(value);
    }
  }
  return raw;
}

Status WriteDepthImage(const std::string& path, const cv::Mat& depth,
                       double scale) {
  StatusOr<cv::Mat> raw = DepthToRaw(depth, scale);
  if (!raw.ok()) {
    return Status(raw.status().code(), path + ": " + raw.status().message());
  }
  return EncodeAndWrite(path, *raw, {});
}

Status WriteColorImage(const std::string& path, const cv::Mat& color) {
  if (color.depth() != CV_8U ||
      (color.channels() != 3 && color.channels() != 1)) {
    return InvalidArgument("colour image for '" + path +
                           "' must be CV_8UC3 (BGR) or CV_8UC1");
  }
  return EncodeAndWrite(path, color, {cv::IMWRITE_JPEG_QUALITY, 95});
}

Status CheckSameSize(const cv::Mat& color, const cv::Mat& depth,
                     const std::string& frame) {
  if (color.size() == depth.size()) return Status::Ok();
  return DataError(frame + ": colour is " + std::to_string(color.cols) + "x" +
                   std::to_string(color.rows) + " but depth is " +
                   std::to_string(depth.cols) + "x" +
                   std::to_string(depth.rows) +
                   "; expected registered images of the same size");
}

}  // namespace bundle
