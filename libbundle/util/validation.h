// The message form of every options struct's Validate() (STYLE.md):
//   "<key> = <value>; <rule>", e.g. "tsdf.voxel_size = -1; must be > 0".
#ifndef LIBBUNDLE_UTIL_VALIDATION_H_
#define LIBBUNDLE_UTIL_VALIDATION_H_

#include <sstream>
#include <string>

namespace bundle {

// Writes `message` to *error (when non-null) and returns false: the one
// failure helper of every Validate(), `return Fail(error, "x = 1; ...");`.
inline bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

// A child's Validate() outcome under `prefix`: when !ok, *error becomes
// prefix + the child's message (keys relative to the child, e.g.
// "scale = 0; ..." under "solver.loss_" is "solver.loss_scale = 0; ...").
// Returns ok.
inline bool ValidateChild(bool ok, const std::string& prefix,
                          const std::string& child_error, std::string* error) {
  return ok || Fail(error, prefix + child_error);
}

// Writes "<key> = <value>; <rule>" to *error (when non-null); returns false so
// a Validate() can `return ValidationError(error, "x", x, "must be > 0");`.
template <typename T>
bool ValidationError(std::string* error, const std::string& key, const T& value,
                     const std::string& rule) {
  if (error != nullptr) {
    std::ostringstream message;
    message << key << " = " << value << "; " << rule;
    *error = message.str();
  }
  return false;
}

}  // namespace bundle

#endif  // LIBBUNDLE_UTIL_VALIDATION_H_
