#include "libbundle/io/sequence.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "libbundle/io/camera_presets.h"
#include "libbundle/io/image_io.h"
#include "libbundle/io/internal/readers.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

std::string Size(const cv::Mat& image) {
  return std::to_string(image.cols) + "x" + std::to_string(image.rows);
}

bool HasGtFreiburg(const std::vector<std::string>& files) {
  return std::any_of(files.begin(), files.end(), [](const std::string& f) {
    return EndsWith(f, ".gt.freiburg");
  });
}

const char* const kAssociationNames[] = {"associations.txt", "association.txt",
                                         "associate.txt", "assoc.txt",
                                         "associated.txt"};

// The first timestamp of an associations file, or NaN.
double FirstTimestamp(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = SplitWhitespace(line);
    if (fields.empty() || StartsWith(fields[0], "#")) continue;
    double t = 0.0;
    return ParseDouble(fields[0], &t) ? t : std::nan("");
  }
  return std::nan("");
}

}  // namespace

namespace internal {

bool IsDirectory(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec);
}

bool IsFile(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

Status CheckFolder(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return NotFound("sequence folder '" + path + "' does not exist");
  }
  if (!IsDirectory(path)) {
    return DataError("'" + path +
                     "' is not a folder; this format is a "
                     "sequence folder");
  }
  return Status::Ok();
}

std::vector<std::string> ListFiles(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

double DepthScaleFor(const SequenceOptions& options, double format_default) {
  return options.depth_scale > 0.0 ? options.depth_scale : format_default;
}

Status AttachGroundTruthFile(const std::string& found,
                             const SequenceOptions& options,
                             std::vector<FrameInfo>* frames,
                             SequenceInfo* info) {
  const std::string path =
      options.groundtruth.empty() ? found : options.groundtruth;
  if (path.empty()) {
    info->groundtruth_path.clear();
    info->num_gt_missing = static_cast<int>(frames->size());
    return Status::Ok();
  }
  StatusOr<Trajectory> trajectory = ReadTrajectory(path);
  if (!trajectory.ok()) return trajectory.status();
  return AttachGroundTruth(ValidPoses(*trajectory), path, options, frames,
                           info);
}

}  // namespace internal

const std::vector<std::string>& SequenceFormatNames() {
  static const std::vector<std::string> kNames = {"tum", "icl", "7scenes",
                                                  "redwood", "sens"};
  return kNames;
}

bool SequenceOptions::Validate(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  const std::vector<std::string>& names = SequenceFormatNames();
  if (format != "auto" &&
      std::find(names.begin(), names.end(), format) == names.end()) {
    return fail("sequence.format = '" + format + "'; must be one of auto, " +
                JoinNames(names));
  }
  if (!(depth_scale >= 0.0) || !std::isfinite(depth_scale)) {
    return fail("sequence.depth_scale = " + FormatDouble(depth_scale) +
                "; must be > 0 (or 0 for the format's own)");
  }
  if (!(gt_max_dt >= 0.0) || !std::isfinite(gt_max_dt)) {
    return fail("sequence.gt_max_dt = " + FormatDouble(gt_max_dt) +
                "; must be >= 0 and finite");
  }
  if (!(gt_max_interpolation_dt >= 0.0) ||
      !std::isfinite(gt_max_interpolation_dt)) {
    return fail("sequence.gt_max_interpolation_dt = " +
                FormatDouble(gt_max_interpolation_dt) +
                "; must be >= 0 and finite");
  }
  if (association_mode != "nearest" && association_mode != "associate_py") {
    return fail("sequence.association_mode = '" + association_mode +
                "'; must be nearest or associate_py");
  }
  if (!(association_max_dt > 0.0) || !std::isfinite(association_max_dt)) {
    return fail("sequence.association_max_dt = " +
                FormatDouble(association_max_dt) + "; must be > 0 and finite");
  }
  return true;
}

FrameListReader::FrameListReader(SequenceInfo info,
                                 std::vector<FrameInfo> frames)
    : info_(std::move(info)), frames_(std::move(frames)) {
  for (size_t i = 0; i < frames_.size(); ++i) {
    CHECK_EQ(frames_[i].index, static_cast<int>(i));
  }
}

const FrameInfo& FrameListReader::Frame(int index) const {
  CHECK_GE(index, 0);
  CHECK_LT(index, NumFrames());
  return frames_[index];
}

StatusOr<RgbdFrame> FrameListReader::ReadFrame(int index) const {
  if (index < 0 || index >= NumFrames()) {
    return InvalidArgument("frame " + std::to_string(index) +
                           " out of range; the sequence has " +
                           std::to_string(NumFrames()) + " frames");
  }
  RgbdFrame frame;
  frame.info = frames_[index];
  const std::string name = "frame " + std::to_string(index) + " (" +
                           frame.info.color_path +
                           (frame.info.depth_path != frame.info.color_path
                                ? ", " + frame.info.depth_path
                                : std::string()) +
                           ")";
  Status status = ReadImages(frame.info, &frame.color, &frame.depth);
  if (!status.ok()) {
    return Status(status.code(),
                  "frame " + std::to_string(index) + ": " + status.message());
  }
  CHECK_EQ(frame.color.type(), CV_8UC3) << name;
  CHECK_EQ(frame.depth.type(), CV_32FC1) << name;
  BUNDLE_RETURN_IF_ERROR(CheckSameSize(frame.color, frame.depth, name));
  if (frame.color.cols != info_.camera.width ||
      frame.color.rows != info_.camera.height) {
    return DataError(name + ": images are " + Size(frame.color) +
                     " but camera '" + info_.camera.name + "' is " +
                     std::to_string(info_.camera.width) + "x" +
                     std::to_string(info_.camera.height) +
                     "; give a camera of the images' size");
  }
  return frame;
}

Status ChooseCamera(const SequenceOptions& options,
                    const CameraIntrinsics* from_data,
                    const std::string& data_reason, SequenceInfo* info) {
  if (!options.camera.empty()) {
    // The camera is an option value: a file that is missing or a folder is
    // bad usage like an unknown preset (InvalidArgument, exit 2).
    StatusOr<CameraIntrinsics> camera = LoadCamera(options.camera);
    if (!camera.ok()) {
      return InvalidArgument("camera: " + camera.status().message());
    }
    info->camera = *camera;
    info->camera_reason = "given explicitly (camera = " + options.camera + ")";
    return Status::Ok();
  }
  if (from_data != nullptr) {
    info->camera = *from_data;
    info->camera_reason = data_reason;
    return Status::Ok();
  }
  StatusOr<CameraIntrinsics> fallback = CameraPreset("primesense_default");
  if (!fallback.ok()) return fallback.status();
  info->camera = *fallback;
  info->camera_reason = data_reason + "; fell back to primesense_default";
  return Status::Ok();
}

Status AttachGroundTruth(const Trajectory& groundtruth,
                         const std::string& groundtruth_path,
                         const SequenceOptions& options,
                         std::vector<FrameInfo>* frames, SequenceInfo* info) {
  for (size_t k = 1; k < groundtruth.size(); ++k) {
    if (!(groundtruth[k].timestamp > groundtruth[k - 1].timestamp)) {
      return DataError(groundtruth_path + ": GT timestamps not increasing (" +
                       FormatDouble(groundtruth[k - 1].timestamp) + " then " +
                       FormatDouble(groundtruth[k].timestamp) + ")");
    }
  }
  info->groundtruth_path = groundtruth_path;
  info->num_gt_poses = static_cast<int>(groundtruth.size());
  info->num_gt_exact = info->num_gt_interpolated = info->num_gt_missing = 0;
  info->gt_gaps.clear();
  const int n = static_cast<int>(groundtruth.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int gap_interval = -1;  // the GT interval of the open gap, or -1
  for (FrameInfo& frame : *frames) {
    frame.world_from_cam_gt.reset();
    frame.gt_interpolated = false;
    const double t = frame.timestamp;
    // First GT pose at or after t.
    const int after = static_cast<int>(
        std::lower_bound(groundtruth.begin(), groundtruth.end(), t,
                         [](const StampedPose& pose, double time) {
                           return pose.timestamp < time;
                         }) -
        groundtruth.begin());
    const int before = after - 1;
    int nearest = -1;
    double nearest_dt = kInf;
    if (after < n) {
      nearest = after;
      nearest_dt = groundtruth[after].timestamp - t;
    }
    if (before >= 0 && t - groundtruth[before].timestamp < nearest_dt) {
      nearest = before;
      nearest_dt = t - groundtruth[before].timestamp;
    }
    // The GT poses bracketing t, both close enough to interpolate.
    const bool bracketed =
        before >= 0 && after < n &&
        t - groundtruth[before].timestamp <= options.gt_max_interpolation_dt &&
        groundtruth[after].timestamp - t <= options.gt_max_interpolation_dt;
    auto interpolated = [&] {
      const double a = groundtruth[before].timestamp;
      const double b = groundtruth[after].timestamp;
      return Interpolate(groundtruth[before].world_from_cam,
                         groundtruth[after].world_from_cam, (t - a) / (b - a));
    };
    if (nearest >= 0 && nearest_dt <= options.gt_max_dt) {
      frame.world_from_cam_gt =
          bracketed ? interpolated() : groundtruth[nearest].world_from_cam;
      ++info->num_gt_exact;
      gap_interval = -1;
      continue;
    }
    if (bracketed) {
      frame.world_from_cam_gt = interpolated();
      frame.gt_interpolated = true;
      ++info->num_gt_interpolated;
    } else {
      ++info->num_gt_missing;
    }
    if (gap_interval != after) {
      GtGap gap;
      gap.begin = before >= 0 ? groundtruth[before].timestamp : -kInf;
      gap.end = after < n ? groundtruth[after].timestamp : kInf;
      gap.first_frame = frame.index;
      info->gt_gaps.push_back(gap);
      gap_interval = after;
    }
    GtGap& gap = info->gt_gaps.back();
    gap.last_frame = frame.index;
    if (frame.gt_interpolated) {
      ++gap.num_interpolated;
    } else {
      ++gap.num_missing;
    }
  }
  return Status::Ok();
}

StatusOr<std::string> DetectSequenceFormat(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return NotFound("sequence '" + path + "' does not exist");
  }
  if (internal::IsFile(path)) {
    if (EndsWith(ToLower(path), ".sens")) return std::string("sens");
    return DataError("sequence '" + path +
                     "' is a file but not a .sens file; expected a .sens "
                     "file or a sequence folder");
  }
  const std::vector<std::string> files = internal::ListFiles(path);
  auto has = [&files](const std::string& name) {
    return std::binary_search(files.begin(), files.end(), name);
  };
  const int num_sens = static_cast<int>(std::count_if(
      files.begin(), files.end(),
      [](const std::string& f) { return EndsWith(ToLower(f), ".sens"); }));
  if (num_sens == 1) return std::string("sens");
  if (has("rgb.txt") && has("depth.txt")) {
    return std::string(HasGtFreiburg(files) ? "icl" : "tum");
  }
  for (const char* name : kAssociationNames) {
    if (!has(name)) continue;
    const double first = FirstTimestamp(JoinPath(path, name));
    const bool icl =
        HasGtFreiburg(files) || (std::isfinite(first) && first < 1e6);
    return std::string(icl ? "icl" : "tum");
  }
  // One TUM list without the other is a broken TUM folder, not another
  // format: a TUM folder also holds rgb/ and depth/, which would read as
  // Redwood and fail later for reasons that do not point here.
  if (has("rgb.txt") != has("depth.txt")) {
    const bool rgb = has("rgb.txt");
    return DataError("sequence folder '" + path + "': " +
                     (rgb ? "rgb.txt present but depth.txt missing"
                          : "depth.txt present but rgb.txt missing") +
                     " (a TUM folder needs both lists, or an associations "
                     "file)");
  }
  if (has("frame-000000.color.png")) return std::string("7scenes");
  const bool color_dir =
      std::any_of(files.begin(), files.end(), [&path](const std::string& f) {
        return (f == "color" || f == "image" || f == "rgb") &&
               internal::IsDirectory(JoinPath(path, f));
      });
  if (color_dir && has("depth") &&
      internal::IsDirectory(JoinPath(path, "depth"))) {
    return std::string("redwood");
  }
  if (num_sens > 1) {
    return DataError("sequence folder '" + path + "' holds " +
                     std::to_string(num_sens) +
                     " .sens files; open one of them");
  }
  return DataError(
      "cannot tell the format of sequence folder '" + path +
      "': expected rgb.txt + depth.txt (tum), an associations file (tum or "
      "icl), frame-000000.color.png (7scenes), color/ + depth/ (redwood) or "
      "a .sens file (sens); or give the format explicitly");
}

StatusOr<std::unique_ptr<SequenceReader>> OpenSequence(
    const std::string& path, const SequenceOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return NotFound("sequence '" + path + "' does not exist");
  }
  std::string format = options.format;
  if (format == "auto") {
    StatusOr<std::string> detected = DetectSequenceFormat(path);
    if (!detected.ok()) return detected.status();
    format = *detected;
  }
  if (format == "tum") return internal::OpenTumSequence(path, options, false);
  if (format == "icl") return internal::OpenTumSequence(path, options, true);
  if (format == "7scenes") {
    return internal::OpenSevenScenesSequence(path, options);
  }
  if (format == "redwood") return internal::OpenRedwoodSequence(path, options);
  if (format == "sens") return internal::OpenSensSequence(path, options);
  return InvalidArgument("sequence.format = '" + format + "'");
}

}  // namespace bundle
