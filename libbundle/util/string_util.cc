#include "libbundle/util/string_util.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace bundle {

std::string_view Trim(std::string_view s) {
  size_t b = 0;
  size_t e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::vector<std::string> SplitWhitespace(std::string_view s) {
  std::vector<std::string> fields;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    if (j > i) fields.emplace_back(s.substr(i, j - i));
    i = j;
  }
  return fields;
}

std::vector<std::string> Split(std::string_view s, char sep) {
  std::vector<std::string> fields;
  size_t start = 0;
  for (size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == sep) {
      fields.emplace_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
  return fields;
}

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.substr(s.size() - suffix.size()) == suffix;
}

std::string ToLower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool ParseDouble(std::string_view s, double* value) {
  const std::string text(Trim(s));
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE) return false;
  *value = v;
  return true;
}

bool ParseInt(std::string_view s, long long* value) {
  const std::string text(Trim(s));
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size() || errno == ERANGE) return false;
  *value = v;
  return true;
}

std::string FormatDouble(double value, int significant_digits) {
  // A double has at most 17 significant decimal digits.
  significant_digits = std::clamp(significant_digits, 1, 17);
  char buffer[64];
  // The fewest digits that read back as the same double ("0.05", not
  // "0.050000000000000003"), at most significant_digits.
  // Integers below 10^17 keep their digits ("20", not "2e+01").
  if (std::isfinite(value)) {
    const double magnitude = std::fabs(value);
    const int integer_digits =
        magnitude >= 1.0 && magnitude < 1e17
            ? static_cast<int>(std::floor(std::log10(magnitude))) + 1
            : 1;
    for (int digits = 1; digits < significant_digits; ++digits) {
      std::snprintf(buffer, sizeof(buffer), "%.*g", digits, value);
      if (std::strtod(buffer, nullptr) != value) continue;
      if (digits < integer_digits && integer_digits <= significant_digits) {
        std::snprintf(buffer, sizeof(buffer), "%.*g", integer_digits, value);
      }
      return buffer;
    }
  }
  std::snprintf(buffer, sizeof(buffer), "%.*g", significant_digits, value);
  return buffer;
}

}  // namespace bundle
