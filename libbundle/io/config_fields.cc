#include "libbundle/io/config_fields.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace bundle {
namespace internal {
// The column at which a value's "# doc" comment starts (when it fits).
constexpr size_t kCommentColumn = 32;

namespace {

// Shortest "%.<p>g" text that reads back as `value` through `read`.
template <typename T, typename Read>
std::string ShortestText(T value, int max_precision, Read read) {
  char buffer[64];
  const double v = static_cast<double>(value);
  // Whole numbers as such ("100000.0", not "1e+05").
  // (The magnitude test comes first: casting 1e32 to int64_t is undefined.)
  if (std::abs(v) < 1e15 && v == std::trunc(v)) {
    std::snprintf(buffer, sizeof(buffer), "%" PRId64 ".0",
                  static_cast<int64_t>(v));
    return buffer;
  }
  for (int precision = 1; precision <= max_precision; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision,
                  static_cast<double>(value));
    if (read(buffer) == value) break;
  }
  std::string text = buffer;
  // "4" -> "4.0" so that a number field reads as one in the YAML.
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
  return text;
}

template <typename T>
std::string ListText(const std::vector<T>& values) {
  std::string text = "[";
  for (size_t i = 0; i < values.size(); ++i) {
    text += (i == 0 ? "" : ", ") + FieldText(values[i]);
  }
  return text + "]";
}

// *value = the integer at `key` when it lies in [0, max]; the message names
// the key, the value, the range and the origin.
template <typename T>
Status ReadUnsigned(Config* config, const std::string& key, uint64_t max,
                    T* value) {
  if (!config->Has(key)) {
    int64_t ignored = 0;
    return config->Get(key, &ignored);  // remembered as a known key
  }
  int64_t v = 0;
  BUNDLE_RETURN_IF_ERROR(config->Get(key, &v));
  if (v < 0 || static_cast<uint64_t>(v) > max) {
    const std::string range =
        max == UINT64_MAX ? "must be >= 0"
                          : "must be in [0, " + std::to_string(max) + "]";
    return InvalidArgument(key + " = " + std::to_string(v) + "; " + range +
                           " (" + config->Origin(key) + ")");
  }
  *value = static_cast<T>(v);
  return Status::Ok();
}

}  // namespace

std::string FieldText(bool value) { return value ? "true" : "false"; }
std::string FieldText(int value) { return std::to_string(value); }
std::string FieldText(int64_t value) { return std::to_string(value); }
std::string FieldText(uint32_t value) { return std::to_string(value); }
std::string FieldText(uint64_t value) { return std::to_string(value); }
std::string FieldText(double value) {
  return ShortestText(value, 17,
                      [](const char* s) { return std::strtod(s, nullptr); });
}
std::string FieldText(float value) {
  return ShortestText(value, 9, [](const char* s) {
    return static_cast<float>(std::strtod(s, nullptr));
  });
}
std::string FieldText(const std::string& value) {
  return value.empty() ? "''" : value;
}
std::string FieldText(const std::vector<double>& value) {
  return ListText(value);
}
std::string FieldText(const std::vector<int>& value) { return ListText(value); }

std::string FieldKind(const bool*) { return "true or false"; }
std::string FieldKind(const int*) { return "an integer"; }
std::string FieldKind(const int64_t*) { return "an integer"; }
std::string FieldKind(const uint32_t*) { return "an integer in [0, 2^32)"; }
std::string FieldKind(const uint64_t*) { return "an integer >= 0"; }
std::string FieldKind(const double*) { return "a number"; }
std::string FieldKind(const float*) { return "a number"; }
std::string FieldKind(const std::string*) { return "a string"; }
std::string FieldKind(const std::vector<double>*) {
  return "a list of numbers";
}
std::string FieldKind(const std::vector<int>*) { return "a list of integers"; }

Status ReadFieldValue(Config* config, const std::string& key, bool* value) {
  return config->Get(key, value);
}
Status ReadFieldValue(Config* config, const std::string& key, int* value) {
  return config->Get(key, value);
}
Status ReadFieldValue(Config* config, const std::string& key, int64_t* value) {
  return config->Get(key, value);
}
Status ReadFieldValue(Config* config, const std::string& key, uint32_t* value) {
  return ReadUnsigned(config, key, UINT32_MAX, value);
}
Status ReadFieldValue(Config* config, const std::string& key, uint64_t* value) {
  return ReadUnsigned(config, key, UINT64_MAX, value);
}
Status ReadFieldValue(Config* config, const std::string& key, double* value) {
  return config->Get(key, value);
}
Status ReadFieldValue(Config* config, const std::string& key, float* value) {
  return config->Get(key, value);
}
Status ReadFieldValue(Config* config, const std::string& key,
                      std::string* value) {
  return config->Get(key, value);
}
Status ReadFieldValue(Config* config, const std::string& key,
                      std::vector<double>* value) {
  return config->Get(key, value);
}
Status ReadFieldValue(Config* config, const std::string& key,
                      std::vector<int>* value) {
  return config->Get(key, value);
}

Status BadChoice(Config* config, const std::string& key,
                 const std::string& text, const std::string& allowed) {
  return InvalidArgument(key + " = '" + text + "'; must be one of " + allowed +
                         " (" + config->Origin(key) + ")");
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string list;
  for (size_t i = 0; i < names.size(); ++i) {
    list += (i == 0 ? "" : ", ") + names[i];
  }
  return list;
}

}  // namespace internal

void ConfigFieldReader::Custom(const std::string& name,
                               const CustomField& field, const char*) {
  if (!status_.ok()) return;
  const std::string key = path_.Key(name);
  const bool present = config_->Has(key);
  std::string text;
  status_ = config_->Get(key, &text);
  if (!status_.ok() || !present) return;
  for (const std::string& allowed : field.names) {
    if (text == allowed) {
      field.set(text);
      return;
    }
  }
  status_ =
      internal::BadChoice(config_, key, text, internal::JoinNames(field.names));
}

void ConfigFieldWriter::Line(const std::string& text, const char* doc) {
  std::string line(2 * path_.depth(), ' ');
  line += text;
  if (doc != nullptr && *doc != '\0') {
    line.append(line.size() + 1 < internal::kCommentColumn
                    ? internal::kCommentColumn - line.size()
                    : 2,
                ' ');
    line += "# ";
    line += doc;
  }
  out_ += line + "\n";
}

void ConfigFieldExplainer::Add(const std::string& key, const std::string& value,
                               const std::string& kind, const char* doc) {
  keys_.push_back(key);
  const bool exact = key == key_;
  const bool under = key_.empty() || key.rfind(key_ + ".", 0) == 0;
  if (!exact && !under) return;
  text_ += key + ": " + value;
  if (exact) {
    text_ += "\n  " + kind;
    if (doc != nullptr && *doc != '\0') text_ += "\n  " + std::string(doc);
  } else if (doc != nullptr && *doc != '\0') {
    text_ += "  # " + std::string(doc);
  }
  text_ += "\n";
}

}  // namespace bundle
