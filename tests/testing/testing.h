// Test helpers: scratch folders, the shared data folder, random geometry.
#ifndef TESTS_TESTING_TESTING_H_
#define TESTS_TESTING_TESTING_H_

#include <random>
#include <string>

#include "libbundle/geometry/eigen_types.h"
#include "libbundle/geometry/pose.h"

namespace bundle {
namespace testing {

// A fresh, empty folder under the system temp dir, unique per test; removed
// by the destructor unless BUNDLE_KEEP_TEST_DIRS is set.
class ScopedTempDir {
 public:
  ScopedTempDir();
  ~ScopedTempDir();
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// ../shared/data (or $BUNDLE_SHARED_DATA); "" when absent.
std::string SharedDataDir();
// SharedDataDir()/name if it exists, else "". Tests GTEST_SKIP() on "".
std::string SharedDataPath(const std::string& name);

// What a shell command printed and its exit code (-1 if it did not exit).
struct CommandResult {
  int exit_code = -1;
  std::string output;
};
// Runs `command_line` through /bin/sh and collects its stdout (redirect
// stderr in the command line to see it too, e.g. "... 2>&1").
CommandResult RunCommand(const std::string& command_line);

// The bundlekit binary of a command-line test: the test's first argument
// (CMake passes ARGS $<TARGET_FILE:bundlekit>); "" when it has none.
std::string BundlekitBinary();
// Where RunBundlekit sends the command's stderr.
enum class Stderr { kJoined, kDropped };
// RunCommand of "'BundlekitBinary()' <arguments>" with stderr joined to the
// output (2>&1) or dropped (2>/dev/null).
CommandResult RunBundlekit(const std::string& arguments,
                           Stderr stderr_to = Stderr::kJoined);

// Writes text to a file, creating parent folders; CHECK-fails on error.
void WriteTextFile(const std::string& path, const std::string& text);

// A random pose with rotation angle up to max_angle_rad and translation in a
// cube of half-size max_translation.
Pose3d RandomPose(std::mt19937* rng, double max_angle_rad = M_PI,
                  double max_translation = 1.0);
Vector3d RandomVector(std::mt19937* rng, double half_size);

}  // namespace testing
}  // namespace bundle

#endif  // TESTS_TESTING_TESTING_H_
