// What the robustness tests share: they run the real bundlekit binary (its
// path is argv[1]) on small broken or degenerate inputs and check the exit
// code, the message, and that the output folder holds no half-written file.
#ifndef TESTS_ROBUSTNESS_ROBUSTNESS_H_
#define TESTS_ROBUSTNESS_ROBUSTNESS_H_

#include <map>
#include <string>
#include <vector>

#include "tests/testing/testing.h"

namespace bundle {
namespace testing {

// The bundlekit binary under test is BundlekitBinary() (argv[1]); the tests
// run it with RunBundlekit (tests/testing/testing.h).

// Single-quotes a path for /bin/sh.
std::string Quote(const std::string& path);

bool Contains(const std::string& text, const std::string& part);

// The camera of the test sequences: width x height pinhole, no distortion.
// Writes it as YAML to `path`.
void WriteSmallCamera(const std::string& path, int width, int height);

// A short synthetic sequence on disk (bundlekit synth, TUM layout, exact
// depth and colour) with its camera in <dir>/camera.yaml. Written once per
// process per (frames, width, height) into a folder that lives until exit;
// tests copy it before changing anything.
const std::string& SmallSequence(int num_frames, int width, int height);

// Copies folder `from` to `to` (recursively).
void CopyFolder(const std::string& from, const std::string& to);

// An output folder already holding a complete earlier run: trajectory.txt,
// mesh.ply and report.json with known contents.
class EarlierOutputs {
 public:
  explicit EarlierOutputs(const std::string& dir);
  const std::string& dir() const { return dir_; }
  // Files of the earlier run whose bytes changed or that disappeared.
  std::vector<std::string> Changed() const;
  // Names in the folder that look like temp files of an atomic write
  // ("*.tmp.*") or are not among the known outputs.
  std::vector<std::string> Leftovers() const;

 private:
  std::string dir_;
  std::map<std::string, std::string> contents_;
};

// The files of `dir` (names only), sorted.
std::vector<std::string> ListFolder(const std::string& dir);

std::string ReadFile(const std::string& path);

}  // namespace testing
}  // namespace bundle

#endif  // TESTS_ROBUSTNESS_ROBUSTNESS_H_
