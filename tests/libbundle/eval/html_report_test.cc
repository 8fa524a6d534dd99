#include "libbundle/eval/html_report.h"

#include <cmath>

#include <gtest/gtest.h>

#include "libbundle/util/file_util.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

size_t Count(const std::string& text, const std::string& what) {
  size_t count = 0;
  for (size_t pos = text.find(what); pos != std::string::npos;
       pos = text.find(what, pos + 1)) {
    ++count;
  }
  return count;
}

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64Encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64Encode(std::string("\xff\x00\xfe", 3)), "/wD+");
}

TEST(HtmlReport, SelfContainedPageWithEscapedTextFiguresAndImages) {
  HtmlReport report("run <1> & co");
  report.AddSection("Solver");
  report.AddParagraph("cost < 1e-3");
  report.AddKeyValues({{"frames", "60"}});
  report.AddTable({"config", "final cost"}, {{"gn_pcg", "1.5"}, {"lbfgs"}});
  ChartSeries s;
  s.name = "gn";
  s.points = {{0, 1}, {1, 0.5}};
  report.AddLineChart({s}, LineChartOptions(), "cost vs iteration");
  report.AddBarChart("times", {"a", "b"}, {1, 2}, "s");
  report.AddImages({{"view 1", std::string("\x89PNG", 4)}});
  EXPECT_EQ(report.num_figures(), 2);
  EXPECT_EQ(report.num_images(), 1);
  const std::string html = report.Render();
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<title>run &lt;1&gt; &amp; co</title>"),
            std::string::npos);
  EXPECT_NE(html.find("cost &lt; 1e-3"), std::string::npos);
  EXPECT_EQ(Count(html, "<svg xmlns"), 2u);
  EXPECT_EQ(html.find("<?xml"), std::string::npos);
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw==\""),
            std::string::npos);
  // The short row is padded to the header's width.
  EXPECT_NE(html.find("<tr><td>lbfgs</td><td></td></tr>"), std::string::npos);
  // Nothing fetched from elsewhere, no scripts.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org/2000/svg"));
  EXPECT_EQ(html.find("https://"), std::string::npos);

  testing::ScopedTempDir dir;
  ASSERT_TRUE(report.Write(dir.File("report.html")).ok());
  StatusOr<std::string> written = ReadFileToString(dir.File("report.html"));
  ASSERT_TRUE(written.ok());
  EXPECT_EQ(*written, html);
}

TEST(HtmlReport, TrajectoryFiguresShowViewsAteAndRpe) {
  Trajectory gt, est;
  for (int k = 0; k < 30; ++k) {
    const double t = 0.1 * k;
    Pose3d pose(Eigen::Quaterniond::Identity(),
                Vector3d(std::cos(t), std::sin(t), 0.1 * t));
    gt.push_back({t, pose, true});
    const Pose3d moved(pose.rotation(),
                       pose.translation() + Vector3d(0.01 * (k % 3), 0, 0));
    est.push_back({t, moved, true});
  }
  StatusOr<AteResult> ate = ComputeAte(gt, est);
  ASSERT_TRUE(ate.ok());
  RpeOptions rpe_options;
  rpe_options.unit = RpeUnit::kFrames;
  StatusOr<RpeResult> rpe = ComputeRpe(gt, est, rpe_options);
  ASSERT_TRUE(rpe.ok());
  HtmlReport report("eval");
  AddTrajectoryFigures(gt, est, *ate, &*rpe, &report);
  EXPECT_EQ(report.num_figures(), 4);  // top, side, ATE, RPE
  const std::string html = report.Render();
  EXPECT_NE(html.find("Top view (x-y)"), std::string::npos);
  EXPECT_NE(html.find("Side view (x-z)"), std::string::npos);
  EXPECT_NE(html.find("RPE per pair"), std::string::npos);
  EXPECT_EQ(html.find("nan"), std::string::npos);
  HtmlReport without_rpe("eval");
  AddTrajectoryFigures(gt, est, *ate, nullptr, &without_rpe);
  EXPECT_EQ(without_rpe.num_figures(), 3);
}

}  // namespace
}  // namespace bundle
