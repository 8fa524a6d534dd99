#include "tests/robustness/robustness.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <glog/logging.h>
#include <gtest/gtest.h>

#include "libbundle/geometry/camera.h"
#include "libbundle/io/camera_presets.h"

namespace bundle {
namespace testing {
namespace {

// What reconstruct may write into its output folder.
const char* const kOutputNames[] = {"trajectory.txt", "mesh.ply", "report.json",
                                    "report.html", "global_problem.bin"};

}  // namespace

std::string Quote(const std::string& path) { return "'" + path + "'"; }

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

void WriteSmallCamera(const std::string& path, int width, int height) {
  CameraIntrinsics camera;
  camera.name = "small";
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = 0.8 * width;
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);
  WriteTextFile(path, CameraToYaml(camera));
}

const std::string& SmallSequence(int num_frames, int width, int height) {
  // Lives until the process exits (tests copy it), removed at exit.
  static std::map<std::string, std::unique_ptr<ScopedTempDir>> made;
  static std::map<std::string, std::string> paths;
  const std::string key = std::to_string(num_frames) + "_" +
                          std::to_string(width) + "x" + std::to_string(height);
  auto it = paths.find(key);
  if (it != paths.end()) return it->second;
  auto dir = std::make_unique<ScopedTempDir>();
  const std::string path = dir->File("seq");
  const std::string camera = dir->File("camera.yaml");
  WriteSmallCamera(camera, width, height);
  const CommandResult synth =
      RunBundlekit("synth --out " + Quote(path) + " --frames " +
                   std::to_string(num_frames) + " --camera " + Quote(camera) +
                   " --noise none --no-mesh --quiet --seed 3 --threads 2");
  CHECK_EQ(synth.exit_code, 0) << synth.output;
  made[key] = std::move(dir);
  return paths[key] = path;
}

void CopyFolder(const std::string& from, const std::string& to) {
  std::filesystem::copy(from, to, std::filesystem::copy_options::recursive);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> ListFolder(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

EarlierOutputs::EarlierOutputs(const std::string& dir) : dir_(dir) {
  std::filesystem::create_directories(dir);
  contents_["trajectory.txt"] =
      "# timestamp tx ty tz qx qy qz qw\n0.000000 0 0 0 0 0 0 1\n";
  contents_["mesh.ply"] =
      "ply\nformat ascii 1.0\nelement vertex 0\nend_header\n";
  contents_["report.json"] = "{\"earlier\": true}\n";
  for (const auto& [name, text] : contents_) {
    WriteTextFile(dir + "/" + name, text);
  }
}

std::vector<std::string> EarlierOutputs::Changed() const {
  std::vector<std::string> changed;
  for (const auto& [name, text] : contents_) {
    if (ReadFile(dir_ + "/" + name) != text) changed.push_back(name);
  }
  return changed;
}

std::vector<std::string> EarlierOutputs::Leftovers() const {
  std::vector<std::string> left;
  for (const std::string& name : ListFolder(dir_)) {
    const bool known =
        std::find(std::begin(kOutputNames), std::end(kOutputNames), name) !=
        std::end(kOutputNames);
    if (!known || Contains(name, ".tmp.")) left.push_back(name);
  }
  return left;
}

}  // namespace testing
}  // namespace bundle
