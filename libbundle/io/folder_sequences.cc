// 7-Scenes and Redwood / Open3D sequence folders.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <Eigen/Core>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "libbundle/io/camera_presets.h"
#include "libbundle/io/image_io.h"
#include "libbundle/io/internal/readers.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace internal {
namespace {

class ImageFileSequenceReader : public FrameListReader {
 public:
  ImageFileSequenceReader(SequenceInfo info, std::vector<FrameInfo> frames)
      : FrameListReader(std::move(info), std::move(frames)) {}

 protected:
  Status ReadImages(const FrameInfo& frame, cv::Mat* color,
                    cv::Mat* depth) const override {
    StatusOr<cv::Mat> c = ReadColorImage(frame.color_path);
    if (!c.ok()) return c.status();
    DepthEncoding encoding;
    encoding.scale = info_.depth_scale;
    encoding.invalid_value = info_.depth_invalid_value;
    StatusOr<cv::Mat> d = ReadDepthImage(frame.depth_path, encoding);
    if (!d.ok()) return d.status();
    *color = std::move(*c);
    *depth = std::move(*d);
    return Status::Ok();
  }
};

}  // namespace

ReaderOr MakeImageFileReader(SequenceInfo info, std::vector<FrameInfo> frames) {
  return std::unique_ptr<SequenceReader>(
      new ImageFileSequenceReader(std::move(info), std::move(frames)));
}

namespace {

// Neither format has timestamps; frames are taken as 30 Hz.
constexpr double kFrameRate = 30.0;

// A rigid 4x4 world_from_cam from a 7-Scenes .pose.txt (4 lines of 4
// numbers). The rotation is re-orthonormalised (the files hold floats).
StatusOr<Pose3d> ReadPoseMatrix(const std::string& path) {
  const Status readable = CheckReadableFile(path);
  if (!readable.ok()) {
    return Status(readable.code(), "pose file " + readable.message());
  }
  std::ifstream in(path);
  if (!in) return IoError("pose file '" + path + "' cannot be opened");
  Eigen::Matrix4d m;
  std::string line;
  int row = 0;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::vector<std::string> fields = SplitWhitespace(line);
    if (fields.empty()) continue;
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    if (row == 4) return DataError(where + "more than 4 matrix rows");
    if (fields.size() != 4) {
      return DataError(where + "expected 4 numbers, got " +
                       std::to_string(fields.size()));
    }
    for (int c = 0; c < 4; ++c) {
      if (!ParseDouble(fields[c], &m(row, c)) || !std::isfinite(m(row, c))) {
        return DataError(where + "bad matrix entry '" + fields[c] + "'");
      }
    }
    ++row;
  }
  if (row != 4) {
    return DataError(path + ": expected a 4x4 matrix, got " +
                     std::to_string(row) + " rows");
  }
  const Eigen::Matrix3d r = m.block<3, 3>(0, 0);
  if ((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-2 ||
      r.determinant() < 0.0 ||
      (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-6) {
    return DataError(path + ": not a rigid transform");
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
  return Pose3d(rotation, Eigen::Vector3d(m.block<3, 1>(0, 3)));
}

Trajectory ExactTrajectory(const std::vector<FrameInfo>& frames,
                           const std::vector<std::optional<Pose3d>>& poses) {
  Trajectory trajectory;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!poses[i]) continue;
    StampedPose pose;
    pose.timestamp = frames[i].timestamp;
    pose.world_from_cam = *poses[i];
    trajectory.push_back(pose);
  }
  return trajectory;
}

bool IsImageFile(const std::string& name) {
  const std::string lower = ToLower(name);
  return EndsWith(lower, ".png") || EndsWith(lower, ".jpg") ||
         EndsWith(lower, ".jpeg");
}

}  // namespace

ReaderOr OpenSevenScenesSequence(const std::string& path,
                                 const SequenceOptions& options) {
  BUNDLE_RETURN_IF_ERROR(CheckFolder(path));
  SequenceInfo info;
  info.format = "7scenes";
  info.path = path;
  info.depth_scale = DepthScaleFor(options, 1000.0);
  info.depth_invalid_value = 65535;
  info.timestamp_source = "none in the format: frame index / 30 Hz";
  info.notes.push_back(
      "7-Scenes depth is not registered to colour (the dataset's own "
      "calibration caveat)");
  // The colour images: frame-NNNNNN.color.png, six digits.
  const std::string prefix = "frame-";
  const std::string suffix = ".color.png";
  std::vector<std::string> stems;
  const std::vector<std::string> files = ListFiles(path);
  for (const std::string& name : files) {
    if (name.size() != prefix.size() + 6 + suffix.size() ||
        !StartsWith(name, prefix) || !EndsWith(name, suffix)) {
      continue;
    }
    const std::string digits = name.substr(prefix.size(), 6);
    if (std::all_of(digits.begin(), digits.end(),
                    [](char c) { return c >= '0' && c <= '9'; })) {
      stems.push_back(prefix + digits);
    }
  }
  if (stems.empty()) {
    return DataError(path + ": no frame-XXXXXX.color.png images");
  }
  std::vector<FrameInfo> frames(stems.size());
  std::vector<std::optional<Pose3d>> poses(stems.size());
  bool any_pose = false;
  for (size_t i = 0; i < stems.size(); ++i) {
    char expected_name[32];
    std::snprintf(expected_name, sizeof(expected_name), "frame-%06d",
                  static_cast<int>(i));
    const std::string expected = expected_name;
    if (stems[i] != expected) {
      return DataError(path + ": " + expected +
                       ".color.png is missing (frames must be numbered "
                       "from 000000 without gaps; found " +
                       stems[i] + ")");
    }
    FrameInfo& frame = frames[i];
    frame.index = static_cast<int>(i);
    frame.timestamp = frame.depth_timestamp = i / kFrameRate;
    frame.color_path = JoinPath(path, stems[i] + ".color.png");
    frame.depth_path = JoinPath(path, stems[i] + ".depth.png");
    if (!IsFile(frame.depth_path)) {
      return DataError(path + ": " + stems[i] + ".depth.png is missing for " +
                       stems[i] + ".color.png");
    }
    const std::string pose_path = JoinPath(path, stems[i] + ".pose.txt");
    if (IsFile(pose_path)) {
      StatusOr<Pose3d> pose = ReadPoseMatrix(pose_path);
      if (!pose.ok()) return pose.status();
      poses[i] = *pose;
      any_pose = true;
    }
  }
  StatusOr<CameraIntrinsics> preset = CameraPreset("7scenes");
  if (!preset.ok()) return preset.status();
  BUNDLE_RETURN_IF_ERROR(ChooseCamera(
      options, &*preset, "7-Scenes sequences have one fixed camera", &info));
  if (!options.groundtruth.empty()) {
    BUNDLE_RETURN_IF_ERROR(AttachGroundTruthFile("", options, &frames, &info));
  } else if (any_pose) {
    BUNDLE_RETURN_IF_ERROR(AttachGroundTruth(ExactTrajectory(frames, poses),
                                             JoinPath(path, "frame-*.pose.txt"),
                                             options, &frames, &info));
  } else {
    info.num_gt_missing = static_cast<int>(frames.size());
  }
  return MakeImageFileReader(std::move(info), std::move(frames));
}

// Open3D's PinholeCameraIntrinsic JSON: width, height and a column-major
// 3x3 intrinsic_matrix.
StatusOr<CameraIntrinsics> ReadOpen3dIntrinsics(const std::string& path) {
  StatusOr<std::string> text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::parse_error& e) {
    return DataError(path + ": invalid JSON at byte " + std::to_string(e.byte) +
                     ": " + e.what());
  }
  CameraIntrinsics camera;
  camera.name = path;
  try {
    if (!json.is_object() || !json.contains("width") ||
        !json.contains("height") || !json.contains("intrinsic_matrix")) {
      return DataError(path +
                       ": expected keys width, height, intrinsic_matrix");
    }
    camera.width = json.at("width").get<int>();
    camera.height = json.at("height").get<int>();
    const std::vector<double> k =
        json.at("intrinsic_matrix").get<std::vector<double>>();
    if (k.size() != 9) {
      return DataError(path + ": intrinsic_matrix has " +
                       std::to_string(k.size()) + " values; expected 9");
    }
    // Column-major: k[0] = fx, k[4] = fy, k[6] = cx, k[7] = cy.
    camera.fx = k[0];
    camera.fy = k[4];
    camera.cx = k[6];
    camera.cy = k[7];
  } catch (const nlohmann::json::exception& e) {
    return DataError(path + ": " + e.what());
  }
  camera.k1 = camera.k2 = camera.p1 = camera.p2 = camera.k3 = 0.0;
  std::string error;
  if (!camera.Validate(&error)) return DataError(path + ": " + error);
  return camera;
}

ReaderOr OpenRedwoodSequence(const std::string& path,
                             const SequenceOptions& options) {
  BUNDLE_RETURN_IF_ERROR(CheckFolder(path));
  SequenceInfo info;
  info.format = "redwood";
  info.path = path;
  info.depth_scale = DepthScaleFor(options, 1000.0);
  info.timestamp_source = "none in the format: frame index / 30 Hz";
  std::string color_dir;
  for (const char* name : {"color", "image", "rgb"}) {
    if (IsDirectory(JoinPath(path, name))) {
      color_dir = name;
      break;
    }
  }
  if (color_dir.empty()) {
    return DataError(path + ": no color/ (or image/, rgb/) folder");
  }
  if (!IsDirectory(JoinPath(path, "depth"))) {
    return DataError(path + ": no depth/ folder");
  }
  std::vector<std::string> color_files, depth_files;
  for (const std::string& name : ListFiles(JoinPath(path, color_dir))) {
    if (IsImageFile(name)) color_files.push_back(name);
  }
  for (const std::string& name : ListFiles(JoinPath(path, "depth"))) {
    if (IsImageFile(name)) depth_files.push_back(name);
  }
  if (color_files.empty()) {
    return DataError(JoinPath(path, color_dir) + ": no images");
  }
  if (color_files.size() != depth_files.size()) {
    return DataError(path + ": " + color_dir + "/ has " +
                     std::to_string(color_files.size()) +
                     " images but depth/ has " +
                     std::to_string(depth_files.size()));
  }
  std::vector<FrameInfo> frames(color_files.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    frames[i].index = static_cast<int>(i);
    frames[i].timestamp = frames[i].depth_timestamp = i / kFrameRate;
    frames[i].color_path = JoinPath(JoinPath(path, color_dir), color_files[i]);
    frames[i].depth_path = JoinPath(JoinPath(path, "depth"), depth_files[i]);
  }
  const std::string intrinsic_path = JoinPath(path, "camera_intrinsic.json");
  if (IsFile(intrinsic_path)) {
    StatusOr<CameraIntrinsics> camera = ReadOpen3dIntrinsics(intrinsic_path);
    if (!camera.ok()) return camera.status();
    BUNDLE_RETURN_IF_ERROR(
        ChooseCamera(options, &*camera, "from " + intrinsic_path, &info));
  } else {
    BUNDLE_RETURN_IF_ERROR(ChooseCamera(
        options, nullptr, "the folder has no camera_intrinsic.json", &info));
  }
  // The trajectory: trajectory.log, else the only *.log in the folder.
  std::string log_path;
  if (IsFile(JoinPath(path, "trajectory.log"))) {
    log_path = JoinPath(path, "trajectory.log");
  } else {
    std::vector<std::string> logs;
    for (const std::string& name : ListFiles(path)) {
      if (EndsWith(name, ".log")) logs.push_back(name);
    }
    if (logs.size() > 1 && options.groundtruth.empty()) {
      return DataError(path + ": " + std::to_string(logs.size()) +
                       " .log trajectories; give the ground truth "
                       "explicitly");
    }
    if (logs.size() == 1) log_path = JoinPath(path, logs[0]);
  }
  const std::string groundtruth =
      options.groundtruth.empty() ? log_path : options.groundtruth;
  if (!EndsWith(groundtruth, ".log")) {
    BUNDLE_RETURN_IF_ERROR(
        AttachGroundTruthFile(groundtruth, options, &frames, &info));
  } else {
    // .log frame ids are image indices: put them on the frames' 30 Hz clock.
    StatusOr<Trajectory> log = ReadRedwoodLog(groundtruth);
    if (!log.ok()) return log.status();
    Trajectory trajectory = ValidPoses(*log);
    for (StampedPose& pose : trajectory) pose.timestamp /= kFrameRate;
    BUNDLE_RETURN_IF_ERROR(
        AttachGroundTruth(trajectory, groundtruth, options, &frames, &info));
  }
  return MakeImageFileReader(std::move(info), std::move(frames));
}

}  // namespace internal
}  // namespace bundle
