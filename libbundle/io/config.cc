#include "libbundle/io/config.h"

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "libbundle/io/embedded_configs.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {

struct Config::Entry {
  YAML::Node node;
  std::string origin;  // "file:line" or "--set key=value"
  bool consumed = false;
};

namespace {

// How a value looks in a type error: the scalar quoted, or its kind.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "an empty value";
  }
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1,
                         diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

bool ParseBool(const std::string& text, bool* value) {
  const std::string lower = ToLower(text);
  if (lower == "true" || lower == "yes" || lower == "on") {
    *value = true;
    return true;
  }
  if (lower == "false" || lower == "no" || lower == "off") {
    *value = false;
    return true;
  }
  return false;
}

bool ParseFiniteDouble(const std::string& text, double* value) {
  return ParseDouble(text, value) && std::isfinite(*value);
}

bool ParseInt32(const std::string& text, int* value) {
  long long v = 0;
  if (!ParseInt(text, &v) || v < INT_MIN || v > INT_MAX) return false;
  *value = static_cast<int>(v);
  return true;
}

// Configs are small trees: a YAML text with more nodes than this is not one.
constexpr int64_t kMaxConfigNodes = 100000;
// Unknown keys listed in one message; the rest are counted.
constexpr int kMaxListedUnknownKeys = 10;

// Walks the parser's events (nothing is built, so nothing is expanded) and
// refuses anchors and aliases, which yaml-cpp expands when a tree is walked:
// a kilobyte of nested aliases ("billion laughs") becomes billions of keys.
class ConfigEventCheck : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    Node(mark, anchor);
  }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    Fail(mark,
         "YAML aliases (*name) are not allowed in configs; "
         "write the value out");
  }
  void OnScalar(const YAML::Mark& mark, const std::string&,
                YAML::anchor_t anchor, const std::string&) override {
    Node(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&,
                       YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    Node(mark, anchor);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&,
                  YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    Node(mark, anchor);
  }
  void OnMapEnd() override {}

  bool failed() const { return failed_; }
  int line() const { return line_; }  // 1-based
  const std::string& message() const { return message_; }

 private:
  void Node(const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) {
      Fail(mark,
           "YAML anchors (&name) are not allowed in configs; "
           "write the values out");
    } else if (++num_nodes_ > kMaxConfigNodes) {
      Fail(mark, "more than " + std::to_string(kMaxConfigNodes) +
                     " YAML nodes; that is no bundlekit config");
    }
  }
  void Fail(const YAML::Mark& mark, const std::string& message) {
    if (failed_) return;
    failed_ = true;
    line_ = mark.line + 1;
    message_ = message;
  }

  int64_t num_nodes_ = 0;
  bool failed_ = false;
  int line_ = 0;
  std::string message_;
};

// Ok, or InvalidArgument("<source>:<line>: <why>") for YAML text that must not
// be loaded (anchors, aliases, too many nodes). Syntax errors are left to
// YAML::Load, which reports them the same way.
Status CheckConfigEvents(const std::string& yaml, const std::string& source,
                         bool with_line) {
  std::istringstream in(yaml);
  ConfigEventCheck check;
  try {
    YAML::Parser parser(in);
    while (!check.failed() && parser.HandleNextDocument(check)) {
    }
  } catch (const YAML::Exception&) {
    if (!check.failed()) return Status::Ok();
  }
  if (!check.failed()) return Status::Ok();
  return InvalidArgument(
      (with_line ? source + ":" + std::to_string(check.line()) : source) +
      ": " + check.message());
}

}  // namespace

Config::Config() = default;
Config::~Config() = default;
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;

StatusOr<Config> Config::FromFile(const std::string& path) {
  Config config;
  BUNDLE_RETURN_IF_ERROR(config.AddFile(path));
  return config;
}

StatusOr<Config> Config::FromString(const std::string& yaml,
                                    const std::string& source) {
  Config config;
  BUNDLE_RETURN_IF_ERROR(config.AddString(yaml, source));
  return config;
}

Status Config::AddFile(const std::string& path) {
  StatusOr<std::string> text = ReadFileToString(path);
  // A config file named on the command line that cannot be read is a usage
  // error (exit code 2), like everything else about the config.
  if (!text.ok()) {
    return InvalidArgument("config file " + text.status().message());
  }
  return AddString(*text, path);
}

Status Config::AddEmbedded(const std::string& path) {
  const EmbeddedConfigFile* file = FindEmbeddedConfig(path);
  if (file == nullptr) {
    return InvalidArgument("no embedded config '" + path + "'");
  }
  return AddString(std::string(file->contents), path + " (embedded)");
}

Status Config::AddString(const std::string& yaml, const std::string& source) {
  BUNDLE_RETURN_IF_ERROR(CheckConfigEvents(yaml, source, /*with_line=*/true));
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(source + ":" + std::to_string(e.mark.line + 1) +
                           ": YAML error: " + e.msg);
  }
  if (!root.IsNull() && !root.IsMap()) {
    return InvalidArgument(source +
                           ": expected a map of keys at the top level");
  }
  return Add(root, source);
}

Status Config::Add(const YAML::Node& root, const std::string& source) {
  if (!root.IsDefined() || root.IsNull()) return Status::Ok();  // empty file
  std::set<std::string> seen;
  // Flatten into a scratch config first so a bad file changes nothing.
  Config scratch;
  BUNDLE_RETURN_IF_ERROR(scratch.Flatten(root, "", source, &seen));
  for (auto& [key, entry] : scratch.entries_) entries_[key] = std::move(entry);
  return Status::Ok();
}

Status Config::Flatten(const YAML::Node& node, const std::string& prefix,
                       const std::string& source, std::set<std::string>* seen) {
  const bool is_override = StartsWith(source, "--set ");
  if (node.IsMap()) {
    for (YAML::const_iterator it = node.begin(); it != node.end(); ++it) {
      const std::string where =
          is_override
              ? source
              : source + ":" + std::to_string(it->first.Mark().line + 1);
      if (!it->first.IsScalar() || it->first.Scalar().empty()) {
        return InvalidArgument(where + ": keys must be non-empty names");
      }
      const std::string key = prefix.empty()
                                  ? it->first.Scalar()
                                  : prefix + "." + it->first.Scalar();
      if (it->second.IsMap() && it->second.size() > 0) {
        BUNDLE_RETURN_IF_ERROR(Flatten(it->second, key, source, seen));
        continue;
      }
      if (it->second.IsMap()) continue;  // "tsdf: {}" sets nothing
      if (!seen->insert(key).second) {
        return InvalidArgument(where + ": duplicate key '" + key +
                               "' (first at " + entries_[key]->origin + ")");
      }
      auto entry = std::make_unique<Entry>();
      entry->node = it->second;
      entry->origin = where;
      entries_[key] = std::move(entry);
    }
    return Status::Ok();
  }
  // A scalar, list or null at `prefix` (only from an override).
  auto entry = std::make_unique<Entry>();
  entry->node = node;
  entry->origin = source;
  entries_[prefix] = std::move(entry);
  return Status::Ok();
}

Status Config::ApplyOverride(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  const std::string key = eq == std::string::npos
                              ? ""
                              : std::string(Trim(assignment.substr(0, eq)));
  if (key.empty()) {
    return InvalidArgument("--set '" + assignment + "': expected key=value");
  }
  const std::string value = assignment.substr(eq + 1);
  const std::string source = "--set " + assignment;
  BUNDLE_RETURN_IF_ERROR(CheckConfigEvents(value, source, /*with_line=*/false));
  YAML::Node node;
  try {
    node = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(source + ": YAML error in the value: " + e.msg);
  }
  if (node.IsMap() && node.size() == 0) node = YAML::Node();
  YAML::Node root;
  root[key] = node;
  return Add(root, source);
}

Status Config::ApplyOverrides(const std::vector<std::string>& assignments) {
  for (const std::string& assignment : assignments) {
    BUNDLE_RETURN_IF_ERROR(ApplyOverride(assignment));
  }
  return Status::Ok();
}

const Config::Entry* Config::Lookup(const std::string& key) {
  known_keys_.insert(key);
  auto it = entries_.find(key);
  if (it == entries_.end()) return nullptr;
  it->second->consumed = true;
  return it->second.get();
}

Status Config::TypeError(const std::string& key, const Entry& entry,
                         const std::string& expected,
                         const std::string& detail) {
  Status status = InvalidArgument(key + ": expected " + expected + ", got " +
                                  detail + " (" + entry.origin + ")");
  if (first_error_.ok()) first_error_ = status;
  return status;
}

Status Config::Get(const std::string& key, double* value) {
  const Entry* entry = Lookup(key);
  if (entry == nullptr) return Status::Ok();
  double v = 0;
  if (!entry->node.IsScalar() || !ParseFiniteDouble(entry->node.Scalar(), &v)) {
    return TypeError(key, *entry, "a number", Describe(entry->node));
  }
  *value = v;
  return Status::Ok();
}

Status Config::Get(const std::string& key, float* value) {
  const Entry* entry = Lookup(key);
  if (entry == nullptr) return Status::Ok();
  double v = 0;
  if (!entry->node.IsScalar() || !ParseFiniteDouble(entry->node.Scalar(), &v) ||
      std::abs(v) > FLT_MAX) {
    return TypeError(key, *entry, "a number", Describe(entry->node));
  }
  *value = static_cast<float>(v);
  return Status::Ok();
}

Status Config::Get(const std::string& key, int* value) {
  const Entry* entry = Lookup(key);
  if (entry == nullptr) return Status::Ok();
  int v = 0;
  if (!entry->node.IsScalar() || !ParseInt32(entry->node.Scalar(), &v)) {
    return TypeError(key, *entry, "an integer", Describe(entry->node));
  }
  *value = v;
  return Status::Ok();
}

Status Config::Get(const std::string& key, int64_t* value) {
  const Entry* entry = Lookup(key);
  if (entry == nullptr) return Status::Ok();
  long long v = 0;
  if (!entry->node.IsScalar() || !ParseInt(entry->node.Scalar(), &v)) {
    return TypeError(key, *entry, "an integer", Describe(entry->node));
  }
  *value = static_cast<int64_t>(v);
  return Status::Ok();
}

Status Config::Get(const std::string& key, bool* value) {
  const Entry* entry = Lookup(key);
  if (entry == nullptr) return Status::Ok();
  bool v = false;
  if (!entry->node.IsScalar() || !ParseBool(entry->node.Scalar(), &v)) {
    return TypeError(key, *entry, "true or false", Describe(entry->node));
  }
  *value = v;
  return Status::Ok();
}

Status Config::Get(const std::string& key, std::string* value) {
  const Entry* entry = Lookup(key);
  if (entry == nullptr) return Status::Ok();
  if (!entry->node.IsScalar()) {
    return TypeError(key, *entry, "a string", Describe(entry->node));
  }
  *value = entry->node.Scalar();
  return Status::Ok();
}

template <typename T, typename Parse>
Status Config::GetSequence(const std::string& key, std::vector<T>* value,
                           Parse parse) {
  const Entry* entry = Lookup(key);
  if (entry == nullptr) return Status::Ok();
  const std::string expected = std::string("a list of ") + parse.kind;
  if (!entry->node.IsSequence()) {
    return TypeError(key, *entry, expected, Describe(entry->node));
  }
  std::vector<T> values;
  for (size_t i = 0; i < entry->node.size(); ++i) {
    const YAML::Node item = entry->node[i];
    T v{};
    if (!item.IsScalar() || !parse(item.Scalar(), &v)) {
      return TypeError(key, *entry, expected,
                       Describe(item) + " at position " + std::to_string(i));
    }
    values.push_back(v);
  }
  *value = std::move(values);
  return Status::Ok();
}

namespace {
struct DoubleParser {
  const char* kind = "numbers";
  bool operator()(const std::string& s, double* v) const {
    return ParseFiniteDouble(s, v);
  }
};
struct IntParser {
  const char* kind = "integers";
  bool operator()(const std::string& s, int* v) const {
    return ParseInt32(s, v);
  }
};
struct StringParser {
  const char* kind = "strings";
  bool operator()(const std::string& s, std::string* v) const {
    *v = s;
    return true;
  }
};
}  // namespace

Status Config::Get(const std::string& key, std::vector<double>* value) {
  return GetSequence(key, value, DoubleParser());
}

Status Config::Get(const std::string& key, std::vector<int>* value) {
  return GetSequence(key, value, IntParser());
}

Status Config::Get(const std::string& key, std::vector<std::string>* value) {
  return GetSequence(key, value, StringParser());
}

Status Config::GetChoice(const std::string& key,
                         const std::vector<std::string>& names,
                         std::string* text) {
  const Entry* entry = Lookup(key);
  if (entry == nullptr) return Status::Ok();
  std::string list;
  for (size_t i = 0; i < names.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  }
  if (!entry->node.IsScalar() ||
      std::find(names.begin(), names.end(), entry->node.Scalar()) ==
          names.end()) {
    return TypeError(key, *entry, "one of " + list, Describe(entry->node));
  }
  *text = entry->node.Scalar();
  return Status::Ok();
}

ConfigSection Config::Section(const std::string& prefix) {
  return ConfigSection(this, prefix);
}

bool Config::Has(const std::string& key) const {
  return entries_.count(key) > 0;
}

bool Config::HasSection(const std::string& prefix) const {
  auto it = entries_.lower_bound(prefix + ".");
  return it != entries_.end() && StartsWith(it->first, prefix + ".");
}

std::vector<std::string> Config::Keys() const {
  std::vector<std::string> keys;
  for (const auto& [key, entry] : entries_) keys.push_back(key);
  return keys;
}

std::string Config::Origin(const std::string& key) const {
  auto it = entries_.find(key);
  return it == entries_.end() ? "" : it->second->origin;
}

void Config::MarkConsumed(const std::string& key) {
  known_keys_.insert(key);
  auto it = entries_.find(key);
  if (it != entries_.end()) it->second->consumed = true;
}

Status Config::CheckAllConsumed() const {
  if (!first_error_.ok()) return first_error_;
  std::string message;
  int num_unknown = 0;
  for (const auto& [key, entry] : entries_) {
    if (entry->consumed) continue;
    if (++num_unknown > kMaxListedUnknownKeys) continue;
    if (!message.empty()) message += "; ";
    message += "unknown config key '" + key + "' (" + entry->origin + ")";
    std::string best;
    size_t best_distance = std::max<size_t>(2, key.size() / 3) + 1;
    for (const std::string& known : known_keys_) {
      const size_t distance = EditDistance(key, known);
      if (distance < best_distance) {
        best_distance = distance;
        best = known;
      }
    }
    if (!best.empty()) message += "; did you mean '" + best + "'?";
  }
  if (message.empty()) return Status::Ok();
  if (num_unknown > kMaxListedUnknownKeys) {
    message += "; and " + std::to_string(num_unknown - kMaxListedUnknownKeys) +
               " more unknown keys (" + std::to_string(num_unknown) +
               " in all)";
  }
  return InvalidArgument(message);
}

std::string Config::ToYaml() const {
  std::string out;
  for (const auto& [key, entry] : entries_) {
    YAML::Emitter emitter;
    emitter << YAML::Flow << entry->node;
    out += key + ": " + emitter.c_str() + "\n";
  }
  return out;
}

}  // namespace bundle
