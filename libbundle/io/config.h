// YAML configuration with strict keys, typed getters and command-line
// overrides. Config keys map one-to-one to options fields (STYLE.md):
//   tsdf:
//     voxel_size: 0.01      <->  TsdfOptions::voxel_size, key "tsdf.voxel_size"
//
// Usage (one line per field):
//   StatusOr<Config> config = Config::FromFile("configs/default.yaml");
//   config->ApplyOverrides({"tsdf.voxel_size=0.004"});      // --set key=value
//   ConfigSection tsdf = config->Section("tsdf");
//   tsdf.Get("voxel_size", &options.voxel_size);
//   tsdf.GetEnum("mode", &options.mode, {{"fast", Mode::kFast}, ...});
//   ...every component reads its keys...
//   BUNDLE_RETURN_IF_ERROR(config->CheckAllConsumed());
//
// Nested maps flatten to dotted keys; a file may also spell a key dotted
// ("tsdf.voxel_size: 0.01"). Every leaf keeps its origin ("default.yaml:12",
// or "--set tsdf.voxel_size=0.004") for messages. A key absent from the
// config leaves the field at its in-class default.
//
// Errors (all InvalidArgument, i.e. exit code 2):
//   - a config file that is missing or unreadable, naming it;
//   - YAML syntax errors and duplicate keys, with file:line;
//   - YAML anchors and aliases (&a, *a), refused before anything is loaded
//     (yaml-cpp would expand nested aliases into billions of keys), and texts
//     of more than 100000 nodes, with file:line;
//   - a wrong type: "tsdf.voxel_size: expected a number, got 'abc'
//     (default.yaml:12)"; Get returns it and the Config also remembers the
//     first one, so CheckAllConsumed reports it even when the caller ignored
//     the returned Status;
//   - CheckAllConsumed: every key no Get asked for, with its origin and the
//     closest key that was asked for ("did you mean 'tsdf.voxel_size'?"); the
//     first 10 are listed, the rest counted.
#ifndef LIBBUNDLE_IO_CONFIG_H_
#define LIBBUNDLE_IO_CONFIG_H_

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "libbundle/util/status.h"

namespace YAML {
class Node;
}  // namespace YAML

namespace bundle {

class ConfigSection;

class Config {
 public:
  Config();
  ~Config();
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;

  // A config read from a YAML file (the top level must be a map or empty).
  static StatusOr<Config> FromFile(const std::string& path);
  // `source` names the text in messages ("default.yaml (embedded)").
  static StatusOr<Config> FromString(const std::string& yaml,
                                     const std::string& source);

  // Layers a file or text on top: its keys replace existing ones.
  Status AddFile(const std::string& path);
  Status AddString(const std::string& yaml, const std::string& source);
  // The file under configs/ compiled into the library ("default.yaml").
  Status AddEmbedded(const std::string& path);

  // Applies "key=value" (the value is parsed as YAML, so "0.01", "true",
  // "[1, 2]" and "'text'" work); the key may be new. InvalidArgument for a
  // missing '=' or an empty key.
  Status ApplyOverride(const std::string& assignment);
  Status ApplyOverrides(const std::vector<std::string>& assignments);

  // Typed getters. A present key is parsed strictly, marked consumed and
  // stored in *value; an absent key leaves *value unchanged and returns Ok.
  // Numbers must be finite; ints must be integers in range; bools are
  // true/false (also yes/no, on/off); a string takes any scalar.
  Status Get(const std::string& key, double* value);
  Status Get(const std::string& key, float* value);
  Status Get(const std::string& key, int* value);
  Status Get(const std::string& key, int64_t* value);
  Status Get(const std::string& key, bool* value);
  Status Get(const std::string& key, std::string* value);
  Status Get(const std::string& key, std::vector<double>* value);
  Status Get(const std::string& key, std::vector<int>* value);
  Status Get(const std::string& key, std::vector<std::string>* value);

  // A string key mapped through `choices`; the error lists them.
  template <typename Enum>
  Status GetEnum(const std::string& key, Enum* value,
                 const std::vector<std::pair<std::string, Enum>>& choices) {
    std::string text;
    std::vector<std::string> names;
    for (const auto& choice : choices) names.push_back(choice.first);
    BUNDLE_RETURN_IF_ERROR(GetChoice(key, names, &text));
    for (const auto& choice : choices) {
      if (choice.first == text) *value = choice.second;
    }
    return Status::Ok();
  }

  // Keys under "prefix." with their prefix (ConfigSection forwards to these).
  ConfigSection Section(const std::string& prefix);

  bool Has(const std::string& key) const;
  // True if any key starts with "prefix.".
  bool HasSection(const std::string& prefix) const;
  // All keys, sorted.
  std::vector<std::string> Keys() const;
  // "file:line" or "--set ..." for a key; "" when absent.
  std::string Origin(const std::string& key) const;
  // Marks a key as consumed without reading it (keys a caller knowingly
  // ignores, such as a comment field).
  void MarkConsumed(const std::string& key);

  // The first type error any Get saw, else InvalidArgument listing every key
  // no Get asked for, else Ok.
  Status CheckAllConsumed() const;

  // The effective configuration as flat "key: value" YAML lines, sorted.
  std::string ToYaml() const;

 private:
  struct Entry;
  Status Add(const YAML::Node& root, const std::string& source);
  Status Flatten(const YAML::Node& node, const std::string& prefix,
                 const std::string& source, std::set<std::string>* seen);
  // The entry for a present key, marked consumed; nullptr when absent. The
  // key is remembered as known either way (for "did you mean").
  const Entry* Lookup(const std::string& key);
  Status TypeError(const std::string& key, const Entry& entry,
                   const std::string& expected, const std::string& detail);
  Status GetChoice(const std::string& key,
                   const std::vector<std::string>& names, std::string* text);
  template <typename T, typename Parse>
  Status GetSequence(const std::string& key, std::vector<T>* value,
                     Parse parse);

  std::map<std::string, std::unique_ptr<Entry>> entries_;
  std::set<std::string> known_keys_;  // every key a getter asked for
  Status first_error_;
};

// A view of a Config under a prefix: Section("tsdf").Get("voxel_size", &v)
// reads "tsdf.voxel_size".
class ConfigSection {
 public:
  ConfigSection(Config* config, std::string prefix)
      : config_(config), prefix_(std::move(prefix)) {}

  template <typename T>
  Status Get(const std::string& key, T* value) const {
    return config_->Get(Key(key), value);
  }
  template <typename Enum>
  Status GetEnum(
      const std::string& key, Enum* value,
      const std::vector<std::pair<std::string, Enum>>& choices) const {
    return config_->GetEnum(Key(key), value, choices);
  }
  ConfigSection Section(const std::string& name) const {
    return ConfigSection(config_, Key(name));
  }
  bool Has(const std::string& key) const { return config_->Has(Key(key)); }
  // "prefix.key": for messages such as Validate's.
  std::string Key(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }
  const std::string& prefix() const { return prefix_; }
  Config* config() const { return config_; }

 private:
  Config* config_;
  std::string prefix_;
};

// InvalidArgument carrying the message of `options.Validate(&error)`, which
// by STYLE.md names the key ("tsdf.voxel_size = -1; must be > 0").
template <typename Options>
Status ValidateOptions(const Options& options) {
  std::string error;
  if (options.Validate(&error)) return Status::Ok();
  return InvalidArgument(error);
}

}  // namespace bundle

#endif  // LIBBUNDLE_IO_CONFIG_H_
