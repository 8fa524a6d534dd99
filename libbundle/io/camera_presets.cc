#include "libbundle/io/camera_presets.h"

#include <filesystem>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "libbundle/io/embedded_configs.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

constexpr char kPresetFolder[] = "cameras";

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) {
    if (!out.empty()) out += ", ";
    out += item;
  }
  return out;
}

// "source:line: " with yaml-cpp's 0-based line made 1-based.
std::string Where(const std::string& source, const YAML::Mark& mark) {
  if (mark.is_null()) return source + ": ";
  return source + ":" + std::to_string(mark.line + 1) + ": ";
}

}  // namespace

std::vector<std::string> CameraPresetNames() {
  std::vector<std::string> names;
  for (const std::string& path : ListEmbeddedConfigs(kPresetFolder)) {
    std::string name = path.substr(sizeof(kPresetFolder));
    if (EndsWith(name, ".yaml")) name.resize(name.size() - 5);
    names.push_back(name);
  }
  return names;
}

StatusOr<CameraIntrinsics> CameraPreset(const std::string& name) {
  const EmbeddedConfigFile* file =
      FindEmbeddedConfig(std::string(kPresetFolder) + "/" + name + ".yaml");
  if (file == nullptr) {
    return InvalidArgument("unknown camera preset '" + name +
                           "'; valid presets: " + Join(CameraPresetNames()) +
                           " (or a path to a camera .yaml file)");
  }
  StatusOr<CameraIntrinsics> camera = ParseCameraYaml(
      std::string(file->contents), "configs/" + std::string(file->path));
  if (!camera.ok()) return camera.status();
  camera->name = name;
  return camera;
}

bool IsCameraPath(const std::string& preset_or_path) {
  std::error_code ec;
  return std::filesystem::exists(preset_or_path, ec) ||
         preset_or_path.find('/') != std::string::npos ||
         EndsWith(preset_or_path, ".yaml") || EndsWith(preset_or_path, ".yml");
}

StatusOr<CameraIntrinsics> LoadCamera(const std::string& preset_or_path) {
  if (preset_or_path.empty()) {
    return InvalidArgument("camera = ''; expected a preset (" +
                           Join(CameraPresetNames()) +
                           ") or a path to a camera .yaml file");
  }
  if (!IsCameraPath(preset_or_path)) return CameraPreset(preset_or_path);
  StatusOr<std::string> text = ReadFileToString(preset_or_path);
  if (!text.ok()) {
    return Status(text.status().code(),
                  "camera file: " + text.status().message());
  }
  StatusOr<CameraIntrinsics> camera = ParseCameraYaml(*text, preset_or_path);
  if (!camera.ok()) return camera.status();
  camera->name = preset_or_path;
  return camera;
}

StatusOr<CameraIntrinsics> ParseCameraYaml(const std::string& text,
                                           const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return InvalidArgument(Where(source, e.mark) + "invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) {
    return InvalidArgument(source +
                           ": expected a map of camera fields (width, "
                           "height, fx, fy, cx, cy, k1, k2, p1, p2, k3)");
  }
  CameraIntrinsics camera;
  struct Field {
    const char* key;
    double* value;
    int* int_value;
    bool required;
    bool seen;
  };
  Field fields[] = {
      {"width", nullptr, &camera.width, true, false},
      {"height", nullptr, &camera.height, true, false},
      {"fx", &camera.fx, nullptr, true, false},
      {"fy", &camera.fy, nullptr, true, false},
      {"cx", &camera.cx, nullptr, true, false},
      {"cy", &camera.cy, nullptr, true, false},
      {"k1", &camera.k1, nullptr, false, false},
      {"k2", &camera.k2, nullptr, false, false},
      {"p1", &camera.p1, nullptr, false, false},
      {"p2", &camera.p2, nullptr, false, false},
      {"k3", &camera.k3, nullptr, false, false},
  };
  camera.k1 = camera.k2 = camera.p1 = camera.p2 = camera.k3 = 0.0;
  std::vector<std::string> valid_keys;
  for (const Field& field : fields) valid_keys.push_back(field.key);

  for (const auto& entry : root) {
    const std::string key =
        entry.first.IsScalar() ? entry.first.Scalar() : "<non-scalar key>";
    Field* field = nullptr;
    for (Field& candidate : fields) {
      if (key == candidate.key) field = &candidate;
    }
    if (field == nullptr) {
      return InvalidArgument(Where(source, entry.first.Mark()) +
                             "unknown key '" + key +
                             "'; valid keys: " + Join(valid_keys));
    }
    if (field->seen) {
      return InvalidArgument(Where(source, entry.first.Mark()) + "key '" + key +
                             "' given twice");
    }
    field->seen = true;
    const YAML::Node& value = entry.second;
    const std::string where = Where(source, value.Mark()) + "camera." + key;
    if (!value.IsScalar()) {
      return InvalidArgument(where + ": expected a number");
    }
    if (field->int_value != nullptr) {
      long long parsed = 0;
      if (!ParseInt(Trim(value.Scalar()), &parsed) || parsed <= 0 ||
          parsed > 100000) {
        return InvalidArgument(where + " = '" + value.Scalar() +
                               "'; must be an integer in [1, 100000]");
      }
      *field->int_value = static_cast<int>(parsed);
    } else {
      double parsed = 0.0;
      if (!ParseDouble(Trim(value.Scalar()), &parsed)) {
        return InvalidArgument(where + " = '" + value.Scalar() +
                               "'; expected a number");
      }
      *field->value = parsed;
    }
  }
  for (const Field& field : fields) {
    if (field.required && !field.seen) {
      return InvalidArgument(source + ": missing required key '" + field.key +
                             "'");
    }
  }
  std::string error;
  if (!camera.Validate(&error)) {
    return InvalidArgument(source + ": " + error);
  }
  camera.name = source;
  return camera;
}

std::string CameraToYaml(const CameraIntrinsics& camera) {
  std::ostringstream out;
  out << "width: " << camera.width << "\n"
      << "height: " << camera.height << "\n";
  const std::pair<const char*, double> values[] = {
      {"fx", camera.fx}, {"fy", camera.fy}, {"cx", camera.cx},
      {"cy", camera.cy}, {"k1", camera.k1}, {"k2", camera.k2},
      {"p1", camera.p1}, {"p2", camera.p2}, {"k3", camera.k3}};
  for (const auto& [key, value] : values) {
    out << key << ": " << FormatDouble(value) << "\n";
  }
  return out.str();
}

}  // namespace bundle
