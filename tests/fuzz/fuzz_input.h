// What the fuzz targets share: the readers under test take file paths, so each
// input is written to a scratch file first (one folder per process, reused).
#ifndef TESTS_FUZZ_FUZZ_INPUT_H_
#define TESTS_FUZZ_FUZZ_INPUT_H_

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace bundle {
namespace fuzz {

// $TMPDIR/bundle_fuzz_<pid>, created on first use.
inline const std::string& ScratchDir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string path = std::string(tmp != nullptr ? tmp : "/tmp") +
                       "/bundle_fuzz_" + std::to_string(::getpid());
    std::filesystem::create_directories(path);
    return path;
  }();
  return dir;
}

// Writes the bytes to ScratchDir()/name and returns the path.
inline std::string WriteInput(const std::string& name, const uint8_t* data,
                              size_t size) {
  const std::string path = ScratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data),
            static_cast<std::streamsize>(size));
  return path;
}

// A property the reader must keep: abort() (a crash libFuzzer reports) when
// it does not.
inline void Require(bool condition) {
  if (!condition) std::abort();
}

}  // namespace fuzz
}  // namespace bundle

#endif  // TESTS_FUZZ_FUZZ_INPUT_H_
