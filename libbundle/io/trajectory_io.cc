#include "libbundle/io/trajectory_io.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

std::string Where(const std::string& path, size_t line) {
  return path + ":" + std::to_string(line);
}

// Parses a finite double or explains what is wrong with it.
Status ParseFinite(const std::string& text, const std::string& where,
                   const char* what, double* value) {
  if (!ParseDouble(text, value)) {
    return DataError(where + ": " + what + ": cannot parse '" + text +
                     "' as a number");
  }
  if (!std::isfinite(*value)) {
    return DataError(where + ": " + what + " is " + text +
                     "; expected a finite number");
  }
  return Status::Ok();
}

// Replaces commas and tabs by spaces, as evaluate_ate.py's read_file_list.
std::string NormalizeSeparators(std::string line) {
  for (char& c : line) {
    if (c == ',' || c == '\t' || c == '\r') c = ' ';
  }
  return line;
}

std::string FormatTimestamp(double timestamp) {
  // %.6f of 1e300 needs 308 characters: huge stamps in the exact short form.
  if (!(std::fabs(timestamp) < 1e15)) return FormatDouble(timestamp);
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6f", timestamp);
  return buffer;
}

Status CheckIncreasing(const std::string& where, double previous,
                       double current, bool have_previous, const char* what) {
  if (!have_previous) return Status::Ok();
  if (current == previous) {
    return DataError(where + ": duplicate " + std::string(what) + " " +
                     FormatRoundTrip(current));
  }
  if (current < previous) {
    return DataError(where + ": " + std::string(what) + " " +
                     FormatRoundTrip(current) + " is before the previous " +
                     FormatRoundTrip(previous) + "; expected sorted " + what +
                     "s");
  }
  return Status::Ok();
}

Status CheckFinitePose(const StampedPose& pose, size_t index) {
  const Pose3d& p = pose.world_from_cam;
  const bool finite = std::isfinite(pose.timestamp) &&
                      p.translation().allFinite() &&
                      p.rotation().coeffs().allFinite();
  if (!finite) {
    return InvalidArgument("trajectory frame " + std::to_string(index) +
                           " has a non-finite timestamp or pose");
  }
  return Status::Ok();
}

}  // namespace

std::string FormatRoundTrip(double value) {
  for (int digits = 15; digits <= 17; ++digits) {
    const std::string text = FormatDouble(value, digits);
    double back = 0;
    if (ParseDouble(text, &back) && back == value) return text;
  }
  return FormatDouble(value, 17);
}

StatusOr<Trajectory> ReadTumTrajectory(const std::string& path) {
  StatusOr<std::string> contents = ReadFileToString(path);
  if (!contents.ok()) return contents.status();
  // A UTF-8 byte order mark (Windows editors) is no part of the first line.
  if (contents->compare(0, 3, "\xEF\xBB\xBF") == 0) contents->erase(0, 3);
  const std::vector<std::string> lines = Split(*contents, '\n');
  Trajectory trajectory;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string where = Where(path, i + 1);
    const std::string line = NormalizeSeparators(lines[i]);
    const std::string_view trimmed = Trim(line);
    if (trimmed.empty()) continue;
    StampedPose pose;
    if (trimmed[0] == '#') {
      // "# <timestamp> invalid" marks a frame without a pose; other comments
      // are ignored.
      const std::vector<std::string> fields =
          SplitWhitespace(trimmed.substr(1));
      if (fields.size() != 2 || fields[1] != "invalid" ||
          !ParseDouble(fields[0], &pose.timestamp) ||
          !std::isfinite(pose.timestamp)) {
        continue;
      }
      pose.valid = false;
    } else {
      const std::vector<std::string> fields = SplitWhitespace(trimmed);
      if (fields.size() != 8) {
        return DataError(where +
                         ": expected 8 fields 'timestamp tx ty tz qx "
                         "qy qz qw', got " +
                         std::to_string(fields.size()));
      }
      static const char* kNames[8] = {"timestamp", "tx", "ty", "tz",
                                      "qx",        "qy", "qz", "qw"};
      double values[8];
      for (int k = 0; k < 8; ++k) {
        BUNDLE_RETURN_IF_ERROR(
            ParseFinite(fields[k], where, kNames[k], &values[k]));
      }
      const Eigen::Quaterniond q(values[7], values[4], values[5], values[6]);
      if (q.norm() < 1e-12) {
        return DataError(where + ": quaternion (qx qy qz qw) is zero");
      }
      pose.timestamp = values[0];
      pose.world_from_cam =
          Pose3d(q, Eigen::Vector3d(values[1], values[2], values[3]));
    }
    BUNDLE_RETURN_IF_ERROR(CheckIncreasing(
        where, trajectory.empty() ? 0.0 : trajectory.back().timestamp,
        pose.timestamp, !trajectory.empty(), "timestamp"));
    trajectory.push_back(pose);
  }
  return trajectory;
}

Status WriteTumTrajectory(const std::string& path,
                          const Trajectory& trajectory) {
  std::vector<std::string> stamps(trajectory.size());
  for (size_t i = 0; i < trajectory.size(); ++i) {
    BUNDLE_RETURN_IF_ERROR(CheckFinitePose(trajectory[i], i));
    stamps[i] = FormatTimestamp(trajectory[i].timestamp);
    double written = 0;
    double previous = 0;
    if (i > 0 && ParseDouble(stamps[i], &written) &&
        ParseDouble(stamps[i - 1], &previous) && written <= previous) {
      return InvalidArgument(
          "trajectory for " + path + ": frame " + std::to_string(i) +
          " timestamp " + stamps[i] + " is not after frame " +
          std::to_string(i - 1) + " (" + stamps[i - 1] +
          ") at 6 decimals; timestamps must be strictly increasing");
    }
  }
  return WriteFileAtomically(path, [&](std::ostream& out) {
    out << "# timestamp tx ty tz qx qy qz qw\n";
    for (size_t i = 0; i < trajectory.size(); ++i) {
      const StampedPose& pose = trajectory[i];
      if (!pose.valid) {
        out << "# " << stamps[i] << " invalid\n";
        continue;
      }
      const Eigen::Vector3d& t = pose.world_from_cam.translation();
      const Eigen::Quaterniond& q = pose.world_from_cam.rotation();
      out << stamps[i] << ' ' << FormatRoundTrip(t.x()) << ' '
          << FormatRoundTrip(t.y()) << ' ' << FormatRoundTrip(t.z()) << ' '
          << FormatRoundTrip(q.x()) << ' ' << FormatRoundTrip(q.y()) << ' '
          << FormatRoundTrip(q.z()) << ' ' << FormatRoundTrip(q.w()) << '\n';
    }
    return Status::Ok();
  });
}

StatusOr<Trajectory> ReadRedwoodLog(const std::string& path) {
  StatusOr<std::string> contents = ReadFileToString(path);
  if (!contents.ok()) return contents.status();
  // A UTF-8 byte order mark (Windows editors) is no part of the first line.
  if (contents->compare(0, 3, "\xEF\xBB\xBF") == 0) contents->erase(0, 3);
  const std::vector<std::string> lines = Split(*contents, '\n');
  Trajectory trajectory;
  size_t i = 0;
  auto next_line = [&](std::vector<std::string>* fields) {
    while (i < lines.size()) {
      *fields = SplitWhitespace(lines[i++]);
      if (!fields->empty()) return true;
    }
    return false;
  };
  std::vector<std::string> fields;
  while (next_line(&fields)) {
    const size_t meta_line = i;
    if (fields.size() != 3) {
      return DataError(Where(path, meta_line) +
                       ": expected 3 metadata numbers 'i j n', got " +
                       std::to_string(fields.size()) + " fields");
    }
    long long meta[3];
    for (int k = 0; k < 3; ++k) {
      if (!ParseInt(fields[k], &meta[k])) {
        return DataError(Where(path, meta_line) + ": metadata '" + fields[k] +
                         "' is not an integer");
      }
    }
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
      if (!next_line(&fields)) {
        return DataError(path + ": truncated: frame " +
                         std::to_string(meta[0]) + " (metadata at line " +
                         std::to_string(meta_line) + ") has " +
                         std::to_string(r) + " of 4 matrix rows");
      }
      const std::string where = Where(path, i);
      if (fields.size() != 4) {
        return DataError(where + ": expected 4 numbers in matrix row " +
                         std::to_string(r) + ", got " +
                         std::to_string(fields.size()));
      }
      for (int c = 0; c < 4; ++c) {
        BUNDLE_RETURN_IF_ERROR(
            ParseFinite(fields[c], where, "matrix entry", &m(r, c)));
      }
    }
    const Eigen::Matrix3d rotation = m.block<3, 3>(0, 0);
    const double orthonormality =
        (rotation.transpose() * rotation - Eigen::Matrix3d::Identity())
            .cwiseAbs()
            .maxCoeff();
    const double last_row =
        (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
    if (orthonormality > 1e-3 || rotation.determinant() < 0 ||
        last_row > 1e-6) {
      return DataError(Where(path, meta_line) + ": frame " +
                       std::to_string(meta[0]) +
                       ": matrix is not a rigid transform (|R^T R - I| = " +
                       FormatDouble(orthonormality, 3) +
                       ", det R = " + FormatDouble(rotation.determinant(), 6) +
                       ", last row must be 0 0 0 1)");
    }
    StampedPose pose;
    pose.timestamp = static_cast<double>(meta[0]);
    pose.world_from_cam = Pose3d::FromMatrix(m);
    BUNDLE_RETURN_IF_ERROR(
        CheckIncreasing(Where(path, meta_line),
                        trajectory.empty() ? 0.0 : trajectory.back().timestamp,
                        pose.timestamp, !trajectory.empty(), "frame id"));
    trajectory.push_back(pose);
  }
  return trajectory;
}

Status WriteRedwoodLog(const std::string& path, const Trajectory& trajectory) {
  for (size_t i = 0; i < trajectory.size(); ++i) {
    BUNDLE_RETURN_IF_ERROR(CheckFinitePose(trajectory[i], i));
  }
  return WriteFileAtomically(path, [&](std::ostream& out) {
    for (size_t i = 0; i < trajectory.size(); ++i) {
      if (!trajectory[i].valid) continue;
      out << i << ' ' << i << ' ' << i + 1 << '\n';
      const Eigen::Matrix4d m = trajectory[i].world_from_cam.ToMatrix();
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
          out << FormatRoundTrip(m(r, c)) << (c == 3 ? '\n' : ' ');
        }
      }
    }
    return Status::Ok();
  });
}

StatusOr<Trajectory> ReadTrajectory(const std::string& path) {
  if (EndsWith(ToLower(path), ".log")) return ReadRedwoodLog(path);
  return ReadTumTrajectory(path);
}

Trajectory ValidPoses(const Trajectory& trajectory) {
  Trajectory valid;
  valid.reserve(trajectory.size());
  for (const StampedPose& pose : trajectory) {
    if (pose.valid) valid.push_back(pose);
  }
  return valid;
}

}  // namespace bundle
