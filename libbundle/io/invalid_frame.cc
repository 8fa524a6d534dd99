#include "libbundle/io/invalid_frame.h"

namespace bundle {

std::string InvalidFrameLine(int index, const std::string& message) {
  const std::string prefix = "frame " + std::to_string(index) + ": ";
  const bool repeats = message.compare(0, prefix.size(), prefix) == 0;
  return "frame " + std::to_string(index) +
         " invalid: " + (repeats ? message.substr(prefix.size()) : message);
}

}  // namespace bundle
