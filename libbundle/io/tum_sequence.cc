// TUM RGB-D and ICL-NUIM (TUM-format release) folders.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <tuple>

#include "libbundle/io/camera_presets.h"
#include "libbundle/io/image_io.h"
#include "libbundle/io/internal/readers.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace internal {
namespace {

struct ListEntry {
  double timestamp = 0.0;
  std::string file;
  int line = 0;
};

struct TimestampList {
  std::string path;
  std::vector<ListEntry> entries;
  std::vector<std::string> comments;  // header / comment lines
};

// Editors on Windows start UTF-8 text with a byte order mark; it is no part
// of the first line's fields.
void SkipUtf8Bom(std::string* line) {
  if (line->compare(0, 3, "\xEF\xBB\xBF") == 0) line->erase(0, 3);
}

// Parses "timestamp filename" lines ('#' comments, blank lines skipped).
// Timestamps must be finite and strictly increasing.
StatusOr<TimestampList> ReadTimestampList(const std::string& path) {
  BUNDLE_RETURN_IF_ERROR(CheckReadableFile(path));
  std::ifstream in(path);
  if (!in) return IoError("cannot open '" + path + "'");
  TimestampList list;
  list.path = path;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line_number == 1) SkipUtf8Bom(&line);
    const std::string_view trimmed = Trim(line);
    if (trimmed.empty()) continue;
    if (trimmed[0] == '#') {
      list.comments.emplace_back(trimmed);
      continue;
    }
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    const std::vector<std::string> fields = SplitWhitespace(trimmed);
    if (fields.size() != 2) {
      return DataError(where + "expected 'timestamp filename', got " +
                       std::to_string(fields.size()) + " fields");
    }
    ListEntry entry;
    entry.line = line_number;
    entry.file = fields[1];
    if (!ParseDouble(fields[0], &entry.timestamp)) {
      return DataError(where + "bad timestamp '" + fields[0] + "'");
    }
    if (!std::isfinite(entry.timestamp)) {
      return DataError(where + "timestamp " + fields[0] + " is not finite");
    }
    if (!list.entries.empty()) {
      const ListEntry& previous = list.entries.back();
      if (entry.timestamp == previous.timestamp) {
        return DataError(where + "duplicate timestamp " + fields[0] +
                         " (also on line " + std::to_string(previous.line) +
                         ")");
      }
      if (entry.timestamp < previous.timestamp) {
        return DataError(
            where + "timestamp " + fields[0] + " is before the previous one " +
            FormatDouble(previous.timestamp) + " (line " +
            std::to_string(previous.line) + "); timestamps must be sorted");
      }
    }
    list.entries.push_back(entry);
  }
  if (list.entries.empty()) {
    return DataError(path + ": empty list (no 'timestamp filename' lines)");
  }
  return list;
}

struct Pair {
  ListEntry color;
  ListEntry depth;
};

// TUM's associate.py: all pairs with |a - b| < max_dt, sorted by (|dt|, a,
// b), taken greedily when both are still free; the result sorted by a.
std::vector<Pair> AssociateOneToOne(const std::vector<ListEntry>& color,
                                    const std::vector<ListEntry>& depth,
                                    double max_dt) {
  std::vector<std::tuple<double, int, int>> candidates;
  size_t start = 0;
  for (size_t i = 0; i < color.size(); ++i) {
    const double a = color[i].timestamp;
    while (start < depth.size() && depth[start].timestamp <= a - max_dt) {
      ++start;
    }
    for (size_t j = start; j < depth.size(); ++j) {
      if (depth[j].timestamp >= a + max_dt) break;
      const double dt = std::abs(a - depth[j].timestamp);
      if (dt < max_dt) {
        candidates.emplace_back(dt, static_cast<int>(i), static_cast<int>(j));
      }
    }
  }
  // (dt, a, b) order; indices order like timestamps as the lists are sorted.
  std::sort(candidates.begin(), candidates.end());
  std::vector<char> color_used(color.size(), 0), depth_used(depth.size(), 0);
  std::vector<std::pair<int, int>> matches;
  for (const auto& [dt, i, j] : candidates) {
    if (color_used[i] || depth_used[j]) continue;
    color_used[i] = depth_used[j] = 1;
    matches.emplace_back(i, j);
  }
  std::sort(matches.begin(), matches.end());
  std::vector<Pair> pairs;
  pairs.reserve(matches.size());
  for (const auto& [i, j] : matches) pairs.push_back({color[i], depth[j]});
  return pairs;
}

// Every colour image with its nearest depth image, when |dt| < max_dt (ties:
// the earlier depth image). A depth image may serve two colour images.
std::vector<Pair> AssociateNearest(const std::vector<ListEntry>& color,
                                   const std::vector<ListEntry>& depth,
                                   double max_dt) {
  std::vector<Pair> pairs;
  size_t j = 0;
  for (const ListEntry& c : color) {
    while (j + 1 < depth.size() &&
           std::abs(depth[j + 1].timestamp - c.timestamp) <
               std::abs(depth[j].timestamp - c.timestamp)) {
      ++j;
    }
    if (std::abs(depth[j].timestamp - c.timestamp) < max_dt) {
      pairs.push_back({c, depth[j]});
    }
  }
  return pairs;
}

// "t_rgb rgb_file t_depth depth_file" (or depth first, as ICL-NUIM's
// associations.txt has it: the column whose file names contain "depth" is
// the depth column).
StatusOr<std::vector<Pair>> ReadAssociations(
    const std::string& path, std::vector<std::string>* comments) {
  BUNDLE_RETURN_IF_ERROR(CheckReadableFile(path));
  std::ifstream in(path);
  if (!in) return IoError("cannot open '" + path + "'");
  std::vector<Pair> pairs;
  std::string line;
  int line_number = 0;
  int depth_first = -1;  // unknown yet
  while (std::getline(in, line)) {
    ++line_number;
    if (line_number == 1) SkipUtf8Bom(&line);
    const std::string_view trimmed = Trim(line);
    if (trimmed.empty()) continue;
    if (trimmed[0] == '#') {
      comments->emplace_back(trimmed);
      continue;
    }
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    const std::vector<std::string> fields = SplitWhitespace(trimmed);
    if (fields.size() != 4) {
      return DataError(where +
                       "expected 'rgb_timestamp rgb_file depth_timestamp "
                       "depth_file', got " +
                       std::to_string(fields.size()) + " fields");
    }
    if (depth_first < 0) {
      const bool first_is_depth =
          fields[1].find("depth") != std::string::npos &&
          fields[3].find("depth") == std::string::npos;
      depth_first = first_is_depth ? 1 : 0;
    }
    ListEntry a, b;
    a.line = b.line = line_number;
    a.file = fields[1];
    b.file = fields[3];
    for (const auto& [text, value] :
         {std::pair<const std::string&, double*>(fields[0], &a.timestamp),
          std::pair<const std::string&, double*>(fields[2], &b.timestamp)}) {
      if (!ParseDouble(text, value)) {
        return DataError(where + "bad timestamp '" + text + "'");
      }
      if (!std::isfinite(*value)) {
        return DataError(where + "timestamp " + text + " is not finite");
      }
    }
    Pair pair = depth_first == 1 ? Pair{b, a} : Pair{a, b};
    if (!pairs.empty()) {
      const ListEntry& previous = pairs.back().color;
      if (pair.color.timestamp == previous.timestamp) {
        return DataError(where + "duplicate colour timestamp " +
                         FormatDouble(pair.color.timestamp) +
                         " (also on line " + std::to_string(previous.line) +
                         ")");
      }
      if (pair.color.timestamp < previous.timestamp) {
        return DataError(
            where + "colour timestamp " + FormatDouble(pair.color.timestamp) +
            " is before the previous one " + FormatDouble(previous.timestamp) +
            " (line " + std::to_string(previous.line) +
            "); timestamps must be sorted");
      }
    }
    pairs.push_back(pair);
  }
  if (pairs.empty()) {
    return DataError(path + ": empty associations file");
  }
  return pairs;
}

// "freiburg1" / "freiburg2" / "freiburg3" in a header line or name.
int FreiburgNumber(const std::string& text) {
  const std::string word = "freiburg";
  for (size_t at = text.find(word); at != std::string::npos;
       at = text.find(word, at + 1)) {
    const size_t digit = at + word.size();
    if (digit < text.size() && text[digit] >= '1' && text[digit] <= '3') {
      return text[digit] - '0';
    }
  }
  return 0;
}

std::string FindAssociations(const std::string& dir,
                             const SequenceOptions& options) {
  if (!options.associations.empty()) return options.associations;
  for (const char* name : {"associations.txt", "association.txt",
                           "associate.txt", "assoc.txt", "associated.txt"}) {
    const std::string path = JoinPath(dir, name);
    if (IsFile(path)) return path;
  }
  return "";
}

}  // namespace

ReaderOr OpenTumSequence(const std::string& path,
                         const SequenceOptions& options, bool icl) {
  BUNDLE_RETURN_IF_ERROR(CheckFolder(path));
  SequenceInfo info;
  info.format = icl ? "icl" : "tum";
  info.path = path;
  info.depth_scale = DepthScaleFor(options, 5000.0);

  std::vector<Pair> pairs;
  std::vector<std::string> header;  // comment lines that may name the camera
  std::string header_source;
  const std::string associations = FindAssociations(path, options);
  if (!associations.empty()) {
    std::vector<std::string> comments;
    StatusOr<std::vector<Pair>> read =
        ReadAssociations(associations, &comments);
    if (!read.ok()) return read.status();
    pairs = std::move(*read);
    info.association = "from " + associations;
    header = comments;
    header_source = associations;
  }
  // rgb.txt's header names the recording even when an associations file
  // pairs the frames.
  const std::string rgb_path = JoinPath(path, "rgb.txt");
  const std::string depth_path = JoinPath(path, "depth.txt");
  if (pairs.empty()) {
    StatusOr<TimestampList> color = ReadTimestampList(rgb_path);
    if (!color.ok()) {
      return Status(color.status().code(),
                    "colour list: " + color.status().message());
    }
    StatusOr<TimestampList> depth = ReadTimestampList(depth_path);
    if (!depth.ok()) {
      return Status(depth.status().code(),
                    "depth list: " + depth.status().message());
    }
    const bool one_to_one = options.association_mode == "associate_py";
    pairs = one_to_one ? AssociateOneToOne(color->entries, depth->entries,
                                           options.association_max_dt)
                       : AssociateNearest(color->entries, depth->entries,
                                          options.association_max_dt);
    std::vector<double> used;
    for (const Pair& pair : pairs) used.push_back(pair.depth.timestamp);
    used.erase(std::unique(used.begin(), used.end()), used.end());
    info.num_unpaired_color =
        static_cast<int>(color->entries.size() - pairs.size());
    info.num_unpaired_depth =
        static_cast<int>(depth->entries.size() - used.size());
    info.num_shared_depth = static_cast<int>(pairs.size() - used.size());
    info.association =
        std::string(one_to_one
                        ? "rgb.txt + depth.txt paired one-to-one as TUM's "
                          "associate.py does"
                        : "rgb.txt + depth.txt, each colour image with its "
                          "nearest depth image") +
        " (|dt| < " + FormatDouble(options.association_max_dt) + " s)";
    if (pairs.empty()) {
      return DataError(path +
                       ": no colour image of rgb.txt has a depth image "
                       "of depth.txt within " +
                       FormatDouble(options.association_max_dt) + " s");
    }
    header = color->comments;
    header_source = rgb_path;
  } else if (IsFile(rgb_path)) {
    StatusOr<TimestampList> color = ReadTimestampList(rgb_path);
    if (color.ok()) {
      header = color->comments;
      header_source = rgb_path;
    }
  }
  info.timestamp_source = associations.empty() ? "rgb.txt" : associations;

  std::vector<FrameInfo> frames(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    FrameInfo& frame = frames[i];
    frame.index = static_cast<int>(i);
    frame.timestamp = pairs[i].color.timestamp;
    frame.depth_timestamp = pairs[i].depth.timestamp;
    frame.color_path = JoinPath(path, pairs[i].color.file);
    frame.depth_path = JoinPath(path, pairs[i].depth.file);
  }

  // Camera.
  Status camera_status;
  if (icl) {
    StatusOr<CameraIntrinsics> preset = CameraPreset("icl_nuim");
    if (!preset.ok()) return preset.status();
    camera_status = ChooseCamera(
        options, &*preset, "ICL-NUIM sequences have one fixed camera", &info);
  } else {
    int number = 0;
    std::string evidence;
    for (const std::string& line : header) {
      number = FreiburgNumber(line);
      if (number != 0) {
        evidence = header_source + " header '" + line + "'";
        break;
      }
    }
    if (number == 0) {
      const std::string folder =
          std::filesystem::path(path).lexically_normal().filename().string();
      const std::string name = folder.empty() ? std::filesystem::path(path)
                                                    .lexically_normal()
                                                    .parent_path()
                                                    .filename()
                                                    .string()
                                              : folder;
      number = FreiburgNumber(name);
      if (number != 0) evidence = "folder name '" + name + "'";
    }
    if (number != 0) {
      const std::string preset_name = "tum_fr" + std::to_string(number);
      StatusOr<CameraIntrinsics> preset = CameraPreset(preset_name);
      if (!preset.ok()) return preset.status();
      camera_status = ChooseCamera(options, &*preset,
                                   evidence + " names a freiburg" +
                                       std::to_string(number) + " recording",
                                   &info);
    } else {
      camera_status = ChooseCamera(
          options, nullptr, "the lists name no freiburg1/2/3 recording", &info);
    }
  }
  BUNDLE_RETURN_IF_ERROR(camera_status);

  // Ground truth.
  std::string groundtruth;
  if (IsFile(JoinPath(path, "groundtruth.txt"))) {
    groundtruth = JoinPath(path, "groundtruth.txt");
  } else if (icl) {
    std::vector<std::string> found;
    for (const std::string& name : ListFiles(path)) {
      if (EndsWith(name, ".gt.freiburg")) found.push_back(name);
    }
    if (found.size() > 1 && options.groundtruth.empty()) {
      return DataError(path + ": " + std::to_string(found.size()) +
                       " *.gt.freiburg files; give the ground truth "
                       "explicitly");
    }
    if (found.size() == 1) groundtruth = JoinPath(path, found[0]);
  }
  BUNDLE_RETURN_IF_ERROR(
      AttachGroundTruthFile(groundtruth, options, &frames, &info));
  return MakeImageFileReader(std::move(info), std::move(frames));
}

}  // namespace internal
}  // namespace bundle
