// report.html in a real browser: headless Chromium renders the pages that
// `bundlekit compare` and `bundlekit eval --out` write; the screenshot must
// show the plots (pixels of the curve colours, many non-white pixels) and
// the browser must log no console error. Skips when chromium is absent
// (scripts/deps-debian.txt installs it for CI).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "libbundle/io/bundle_problem_io.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/file_util.h"
#include "tests/testing/synthetic_bundle.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

bool HaveChromium() {
  return testing::RunCommand("command -v chromium >/dev/null 2>&1").exit_code ==
         0;
}

struct Rendered {
  cv::Mat image;    // BGR screenshot
  std::string log;  // chromium's stderr
};

// Screenshot of `html` (width x height CSS pixels).
Rendered Render(const std::string& html, const std::string& dir, int width,
                int height) {
  const std::string shot = dir + "/shot.png";
  const std::string log = dir + "/chromium.log";
  const std::string command =
      "timeout 120 chromium --headless --disable-gpu --no-sandbox "
      "--hide-scrollbars --user-data-dir=" +
      dir + "/profile --enable-logging=stderr --v=0 --screenshot=" + shot +
      " --window-size=" + std::to_string(width) + "," + std::to_string(height) +
      " file://" + html + " >" + log + " 2>&1";
  testing::RunCommand(command);
  Rendered r;
  r.image = cv::imread(shot, cv::IMREAD_COLOR);
  StatusOr<std::string> text = ReadFileToString(log);
  if (text.ok()) r.log = *text;
  return r;
}

int CountNonWhite(const cv::Mat& image, const cv::Rect& region) {
  int n = 0;
  const cv::Mat roi = image(region & cv::Rect(0, 0, image.cols, image.rows));
  for (int y = 0; y < roi.rows; ++y) {
    for (int x = 0; x < roi.cols; ++x) {
      const cv::Vec3b p = roi.at<cv::Vec3b>(y, x);
      if (p[0] < 235 || p[1] < 235 || p[2] < 235) ++n;
    }
  }
  return n;
}

// Pixels within 40 (per channel) of the colour "#rrggbb".
int CountColor(const cv::Mat& image, const std::string& hex) {
  const int r = std::stoi(hex.substr(1, 2), nullptr, 16);
  const int g = std::stoi(hex.substr(3, 2), nullptr, 16);
  const int b = std::stoi(hex.substr(5, 2), nullptr, 16);
  int n = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - b) < 40 && std::abs(p[1] - g) < 40 &&
          std::abs(p[2] - r) < 40) {
        ++n;
      }
    }
  }
  return n;
}

void ExpectNoConsoleErrors(const std::string& log) {
  // Chromium logs page console messages as "CONSOLE(line)" / "Uncaught".
  EXPECT_EQ(log.find("CONSOLE"), std::string::npos) << log;
  EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;
  EXPECT_EQ(log.find("ERR_FILE_NOT_FOUND"), std::string::npos) << log;
}

TEST(ReportBrowser, CompareReportShowsConvergencePlots) {
  if (!HaveChromium()) GTEST_SKIP() << "chromium not installed";
  ASSERT_FALSE(testing::BundlekitBinary().empty());
  testing::ScopedTempDir dir;
  testing::SyntheticBundleOptions options;
  options.num_poses = 10;
  ASSERT_TRUE(WriteBundleProblem(dir.File("p.bin"),
                                 testing::MakeSyntheticBundle(options).problem)
                  .ok());
  const testing::CommandResult run = testing::RunBundlekit(
      "compare " + dir.File("p.bin") +
      " solvers/gn_cholmod.yaml solvers/lm_pcg.yaml solvers/lbfgs.yaml --out " +
      dir.File("out") + " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const Rendered page =
      Render(dir.File("out/report.html"), dir.path(), 1000, 2000);
  ASSERT_FALSE(page.image.empty()) << "no screenshot; chromium said:\n"
                                   << page.log;
  ExpectNoConsoleErrors(page.log);
  // Curves of the three configs (palette colours 0, 1, 2).
  EXPECT_GT(CountColor(page.image, "#2a6fdb"), 200);
  EXPECT_GT(CountColor(page.image, "#d62728"), 100);
  EXPECT_GT(CountColor(page.image, "#2ca02c"), 100);
  // The plots sit below the tables: lots of ink in the lower two thirds.
  EXPECT_GT(CountNonWhite(page.image,
                          cv::Rect(0, page.image.rows / 3, page.image.cols,
                                   2 * page.image.rows / 3)),
            20000);
}

TEST(ReportBrowser, EvalReportShowsTrajectoryViews) {
  if (!HaveChromium()) GTEST_SKIP() << "chromium not installed";
  ASSERT_FALSE(testing::BundlekitBinary().empty());
  testing::ScopedTempDir dir;
  Trajectory gt, est;
  for (int k = 0; k < 60; ++k) {
    const double t = 0.1 * k;
    const Pose3d pose(Eigen::Quaterniond::Identity(),
                      Vector3d(std::cos(t), std::sin(t), 0.05 * t));
    gt.push_back({t, pose, true});
    est.push_back(
        {t,
         Pose3d(pose.rotation(),
                pose.translation() + Vector3d(0.02 * std::sin(3 * t), 0, 0.01)),
         true});
  }
  ASSERT_TRUE(WriteTumTrajectory(dir.File("gt.txt"), gt).ok());
  ASSERT_TRUE(WriteTumTrajectory(dir.File("est.txt"), est).ok());
  const testing::CommandResult run =
      testing::RunBundlekit("eval --gt " + dir.File("gt.txt") + " --est " +
                            dir.File("est.txt") + " --out " + dir.File("out"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const Rendered page =
      Render(dir.File("out/report.html"), dir.path(), 1000, 1600);
  ASSERT_FALSE(page.image.empty()) << page.log;
  ExpectNoConsoleErrors(page.log);
  EXPECT_GT(CountColor(page.image, "#222222"), 200);  // ground truth
  EXPECT_GT(CountColor(page.image, "#2a6fdb"), 200);  // estimate, ATE
  EXPECT_GT(CountColor(page.image, "#2ca02c"), 50);   // RPE
  EXPECT_GT(CountNonWhite(page.image, cv::Rect(0, 200, page.image.cols, 1200)),
            20000);
}

}  // namespace
}  // namespace bundle
