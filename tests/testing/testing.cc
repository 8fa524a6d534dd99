#include "tests/testing/testing.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include <glog/logging.h>
#include <gtest/gtest.h>

namespace bundle {
namespace testing {

ScopedTempDir::ScopedTempDir() {
  const ::testing::TestInfo* info =
      ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = "bundlekit";
  if (info != nullptr) {
    name += std::string("_") + info->test_suite_name() + "_" + info->name();
  }
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  std::string tmpl =
      (std::filesystem::temp_directory_path() / (name + "_XXXXXX")).string();
  CHECK(mkdtemp(tmpl.data()) != nullptr) << "mkdtemp " << tmpl;
  path_ = tmpl;
}

ScopedTempDir::~ScopedTempDir() {
  if (std::getenv("BUNDLE_KEEP_TEST_DIRS") != nullptr) return;
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string SharedDataDir() {
  const char* env = std::getenv("BUNDLE_SHARED_DATA");
  std::error_code ec;
  if (env != nullptr && std::filesystem::is_directory(env, ec)) return env;
  return "";
}

std::string SharedDataPath(const std::string& name) {
  const std::string dir = SharedDataDir();
  if (dir.empty()) return "";
  const std::string path = dir + "/" + name;
  std::error_code ec;
  return std::filesystem::exists(path, ec) ? path : "";
}

CommandResult RunCommand(const std::string& command_line) {
  CommandResult result;
  FILE* pipe = popen(command_line.c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) {
    result.output.append(buffer, n);
  }
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string BundlekitBinary() {
  const std::vector<std::string> argv = ::testing::internal::GetArgvs();
  return argv.size() > 1 ? argv[1] : "";
}

CommandResult RunBundlekit(const std::string& arguments, Stderr stderr_to) {
  return RunCommand("'" + BundlekitBinary() + "' " + arguments +
                    (stderr_to == Stderr::kJoined ? " 2>&1" : " 2>/dev/null"));
}

void WriteTextFile(const std::string& path, const std::string& text) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  std::ofstream out(path, std::ios::binary);
  CHECK(out) << "cannot write " << path;
  out << text;
}

Vector3d RandomVector(std::mt19937* rng, double half_size) {
  std::uniform_real_distribution<double> u(-half_size, half_size);
  return Vector3d(u(*rng), u(*rng), u(*rng));
}

Pose3d RandomPose(std::mt19937* rng, double max_angle_rad,
                  double max_translation) {
  std::uniform_real_distribution<double> angle(0.0, max_angle_rad);
  Vector3d axis = RandomVector(rng, 1.0);
  while (axis.norm() < 1e-3) axis = RandomVector(rng, 1.0);
  const Vector3d omega = axis.normalized() * angle(*rng);
  return Pose3d(QuaternionExp(omega), RandomVector(rng, max_translation));
}

}  // namespace testing
}  // namespace bundle
