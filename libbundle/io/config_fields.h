// Options registered once, read, written and explained from that one list
// (COLMAP's OptionManager). An options struct's field list is a function
//
//   template <typename Visitor>
//   void VisitFields(TsdfOptions& o, Visitor& v) {
//     v.Field("voxel_size", &o.voxel_size, "m (0.004 for detail)");
//     v.Enum("weighting", &o.weighting, kTsdfWeightingNames, "...");
//     v.Section("sub", "doc", [&](Visitor& s) { VisitFields(o.sub, s); });
//   }
//
// naming each key, its field, its allowed values (an enum's name table, a
// Custom field's names, a Field's optional check) and a one-line doc. The
// visitors below walk such a list:
//   ConfigFieldReader   reads the keys present in a Config into the fields
//                       (absent keys keep the fields' values);
//   ConfigFieldWriter   writes the fields as commented YAML (default.yaml,
//                       `bundlekit config --dump`);
//   ConfigFieldExplainer describes one key or every key under a prefix
//                       (`bundlekit config --explain`).
//
// Field types: bool, int, int64_t, uint32_t and uint64_t (read as integers
// in range), double, float, std::string, std::vector<double>,
// std::vector<int>. Errors are InvalidArgument naming the key, the bad value,
// the allowed values and the origin ("default.yaml:12", "--set ...").
#ifndef LIBBUNDLE_IO_CONFIG_FIELDS_H_
#define LIBBUNDLE_IO_CONFIG_FIELDS_H_

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "libbundle/io/config.h"
#include "libbundle/util/enum_names.h"
#include "libbundle/util/status.h"

namespace bundle {

// A range check of a field: true, or false with *error naming `key` and the
// rule ("bundling.num_threads = -2; must be >= 0 (0 = all)").
template <typename T>
using FieldCheck =
    std::function<bool(const std::string& key, const T& value, std::string*)>;

// A field whose text is not one of the plain types: `get` gives its name,
// `set` applies a name from `names` (e.g. solver.loss: problem | l2 | ...).
struct CustomField {
  std::vector<std::string> names;
  std::function<std::string()> get;
  std::function<void(const std::string&)> set;
};

namespace internal {

// The dotted prefix of the sections a visitor is in.
class FieldPath {
 public:
  explicit FieldPath(std::string root) : prefix_(std::move(root)) {}
  std::string Key(const std::string& name) const {
    return prefix_.empty() ? name : prefix_ + "." + name;
  }
  template <typename Self, typename Visit>
  void Nested(Self& self, const std::string& name, Visit&& visit) {
    const std::string saved = prefix_;
    prefix_ = Key(name);
    ++depth_;
    visit(self);
    --depth_;
    prefix_ = saved;
  }
  int depth() const { return depth_; }

 private:
  std::string prefix_;
  int depth_ = 0;
};

// Value text as YAML: shortest round-trip numbers, [a, b] lists, '' for an
// empty string.
std::string FieldText(bool value);
std::string FieldText(int value);
std::string FieldText(int64_t value);
std::string FieldText(uint32_t value);
std::string FieldText(uint64_t value);
std::string FieldText(double value);
std::string FieldText(float value);
std::string FieldText(const std::string& value);
std::string FieldText(const std::vector<double>& value);
std::string FieldText(const std::vector<int>& value);

// What a value must be, for --explain: "a number", "true or false", ...
std::string FieldKind(const bool*);
std::string FieldKind(const int*);
std::string FieldKind(const int64_t*);
std::string FieldKind(const uint32_t*);
std::string FieldKind(const uint64_t*);
std::string FieldKind(const double*);
std::string FieldKind(const float*);
std::string FieldKind(const std::string*);
std::string FieldKind(const std::vector<double>*);
std::string FieldKind(const std::vector<int>*);

// Reads `key` of `config` into *value (Config's strict grammar); unsigned
// fields are read as integers and must lie in their range.
Status ReadFieldValue(Config* config, const std::string& key, bool* value);
Status ReadFieldValue(Config* config, const std::string& key, int* value);
Status ReadFieldValue(Config* config, const std::string& key, int64_t* value);
Status ReadFieldValue(Config* config, const std::string& key, uint32_t* value);
Status ReadFieldValue(Config* config, const std::string& key, uint64_t* value);
Status ReadFieldValue(Config* config, const std::string& key, double* value);
Status ReadFieldValue(Config* config, const std::string& key, float* value);
Status ReadFieldValue(Config* config, const std::string& key,
                      std::string* value);
Status ReadFieldValue(Config* config, const std::string& key,
                      std::vector<double>* value);
Status ReadFieldValue(Config* config, const std::string& key,
                      std::vector<int>* value);

// "key = 'text'; must be one of a, b, c (origin)".
Status BadChoice(Config* config, const std::string& key,
                 const std::string& text, const std::string& allowed);

template <typename Enum, size_t N>
std::vector<std::string> TableNames(const EnumName<Enum> (&table)[N]) {
  std::vector<std::string> names;
  for (const EnumName<Enum>& entry : table) names.push_back(entry.name);
  return names;
}

std::string JoinNames(const std::vector<std::string>& names);

}  // namespace internal

// Reads every registered key present under `root` ("" for the top level).
// The first error stops the reading; status() returns it.
class ConfigFieldReader {
 public:
  ConfigFieldReader(Config* config, std::string root)
      : config_(config), path_(std::move(root)) {}

  template <typename T>
  void Field(const std::string& name, T* field, const char* /*doc*/,
             const FieldCheck<T>& check = nullptr) {
    if (!status_.ok()) return;
    const std::string key = path_.Key(name);
    const bool present = config_->Has(key);
    status_ = internal::ReadFieldValue(config_, key, field);
    if (!status_.ok() || !present || !check) return;
    std::string error;
    if (!check(key, *field, &error)) {
      status_ = InvalidArgument(error + " (" + config_->Origin(key) + ")");
    }
  }
  template <typename E, size_t N>
  void Enum(const std::string& name, E* field, const EnumName<E> (&table)[N],
            const char* /*doc*/) {
    if (!status_.ok()) return;
    const std::string key = path_.Key(name);
    const bool present = config_->Has(key);
    std::string text;
    status_ = config_->Get(key, &text);
    if (status_.ok() && present && !EnumFromName(table, text, field)) {
      status_ = internal::BadChoice(config_, key, text, EnumNameList(table));
    }
  }
  void Custom(const std::string& name, const CustomField& field,
              const char* doc);
  template <typename Visit>
  void Section(const std::string& name, const char* /*doc*/, Visit&& visit) {
    path_.Nested(*this, name, std::forward<Visit>(visit));
  }

  const Status& status() const { return status_; }

 private:
  Config* config_;
  internal::FieldPath path_;
  Status status_;
};

// Writes the fields as YAML, nested by section, each value with its doc as
// a comment. A top-level section's doc becomes a "# --- doc" line above it.
class ConfigFieldWriter {
 public:
  explicit ConfigFieldWriter(std::string root = "") : path_(std::move(root)) {}

  template <typename T>
  void Field(const std::string& name, T* field, const char* doc,
             const FieldCheck<T>& /*check*/ = nullptr) {
    Line(name + ": " + internal::FieldText(*field), doc);
  }
  template <typename E, size_t N>
  void Enum(const std::string& name, E* field, const EnumName<E> (&table)[N],
            const char* doc) {
    Line(name + ": " + EnumToName(table, *field), doc);
  }
  void Custom(const std::string& name, const CustomField& field,
              const char* doc) {
    Line(name + ": " + field.get(), doc);
  }
  template <typename Visit>
  void Section(const std::string& name, const char* doc, Visit&& visit) {
    if (path_.depth() == 0 && doc != nullptr && *doc != '\0') {
      out_ += "\n# --- " + std::string(doc) + "\n";
    }
    Line(name + ":", path_.depth() == 0 ? "" : doc);
    path_.Nested(*this, name, std::forward<Visit>(visit));
  }

  const std::string& yaml() const { return out_; }

 private:
  void Line(const std::string& text, const char* doc);

  internal::FieldPath path_;
  std::string out_;
};

// Describes the key `key` (its value, kind, allowed values and doc) or, for
// a section, every key under it, one line each.
class ConfigFieldExplainer {
 public:
  explicit ConfigFieldExplainer(std::string key, std::string root = "")
      : key_(std::move(key)), path_(std::move(root)) {}

  template <typename T>
  void Field(const std::string& name, T* field, const char* doc,
             const FieldCheck<T>& /*check*/ = nullptr) {
    Add(path_.Key(name), internal::FieldText(*field),
        internal::FieldKind(field), doc);
  }
  template <typename E, size_t N>
  void Enum(const std::string& name, E* field, const EnumName<E> (&table)[N],
            const char* doc) {
    Add(path_.Key(name), EnumToName(table, *field),
        "one of " + EnumNameList(table), doc);
  }
  void Custom(const std::string& name, const CustomField& field,
              const char* doc) {
    Add(path_.Key(name), field.get(),
        "one of " + internal::JoinNames(field.names), doc);
  }
  template <typename Visit>
  void Section(const std::string& name, const char* doc, Visit&& visit) {
    const std::string key = path_.Key(name);
    if (key == key_ && doc != nullptr && *doc != '\0') {
      text_ += key + ": " + doc + "\n";
    }
    path_.Nested(*this, name, std::forward<Visit>(visit));
  }

  // Empty when no key is `key` or under it.
  const std::string& text() const { return text_; }
  // Every key visited, in order.
  const std::vector<std::string>& keys() const { return keys_; }

 private:
  void Add(const std::string& key, const std::string& value,
           const std::string& kind, const char* doc);

  std::string key_;
  internal::FieldPath path_;
  std::string text_;
  std::vector<std::string> keys_;
};

}  // namespace bundle

#endif  // LIBBUNDLE_IO_CONFIG_FIELDS_H_
