// Regression of `bundlekit compare` on real data (label regression): the
// global keyframe problem of ../shared/data/tum_fr1_xyz_300 solved with
// every config in configs/solvers. The reference of each loss must be a
// converged optimum (libbundle/bundling/problem/bundle_reference.h: the smooth
// piece of the frozen dense association minimised), and every row must be
// within its compare.cost_tolerance of it or flagged by compare with a reason;
// at most compare_tum_fr1_xyz_300.max_flagged rows may be flagged
// (bounds.yaml). Skipped when the data is absent. Prints measured vs bound.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "libbundle/util/file_util.h"
#include "tests/regression/bounds.h"
#include "tests/testing/testing.h"

#ifndef BUNDLE_SOURCE_DIR
#error "BUNDLE_SOURCE_DIR must point at the repository"
#endif

namespace bundle {
namespace {

using testing::Bound;

// Every shipped config but newton: its Hessian by central differences of
// the gradient costs 2n gradients per iteration (168 on this problem), about
// 400 s of the test's time on 2 cores; the synthetic compare regression
// keeps it covered.
std::string SolverConfigFiles() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::string(BUNDLE_SOURCE_DIR) + "/configs/solvers")) {
    if (entry.path().extension() == ".yaml" &&
        entry.path().stem() != "newton") {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::string all;
  for (const std::string& f : files) all += " " + f;
  return all;
}

TEST(CompareTumRegression, EveryConfigWithinToleranceOrFlagged) {
  const std::string path = testing::SharedDataPath("tum_fr1_xyz_300");
  if (path.empty()) GTEST_SKIP() << "tum_fr1_xyz_300 not in shared data";
  ASSERT_FALSE(testing::BundlekitBinary().empty())
      << "pass the bundlekit binary as argument";
  testing::ScopedTempDir dir;
  const testing::CommandResult run = testing::RunBundlekit(
      "compare " + path + SolverConfigFiles() + " --out " + dir.File("out"));
  std::cout << run.output;
  ASSERT_EQ(run.exit_code, 0);
  StatusOr<std::string> text = ReadFileToString(dir.File("out/compare.json"));
  ASSERT_TRUE(text.ok());
  const nlohmann::json json = nlohmann::json::parse(*text);
  ASSERT_GE(json["problem"]["dense_pairs"].get<int>(), 1);
  ASSERT_GE(json["references"].size(), 1u);
  for (const nlohmann::json& ref : json["references"]) {
    std::cout << "reference (loss " << ref["loss"].get<std::string>()
              << "): " << ref["message"].get<std::string>() << "\n";
    EXPECT_TRUE(ref["converged"].get<bool>()) << ref["loss"];
    // The resolution is known (0 at a fixed point of the association).
    EXPECT_GE(ref["association_resolution"].get<double>(), 0.0);
    EXPECT_EQ(ref["fixed_point"].get<bool>(),
              ref["association_changes"].back().get<int64_t>() == 0)
        << ref["loss"];
  }
  int flagged = 0;
  for (const nlohmann::json& r : json["results"]) {
    const std::string name = r["config"];
    const double gap = r["relative_gap"];
    const double tolerance = r["cost_tolerance"];
    const std::string flag = r["flag"];
    const bool within = r["within_tolerance"];
    std::cout << name << ": relative gap " << gap << " vs tolerance "
              << tolerance << (within ? " ok" : " FLAGGED: " + flag) << "\n";
    EXPECT_EQ(within, std::abs(gap) <= tolerance) << name;
    EXPECT_EQ(within, flag.empty()) << name << ": " << flag;
    EXPECT_NE(r["summary"]["termination"], "failure") << name;
    if (!within) ++flagged;
  }
  const double bound = Bound("compare_tum_fr1_xyz_300.max_flagged");
  std::cout << "compare tum_fr1_xyz_300: flagged configs measured " << flagged
            << " vs bound " << bound
            << " (compare_tum_fr1_xyz_300.max_flagged)\n";
  EXPECT_LE(flagged, bound);
}

}  // namespace
}  // namespace bundle
