#include "libbundle/eval/svg_chart.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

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

TEST(SvgChart, LineChartHasOneCurveAndLegendPerSeries) {
  std::vector<ChartSeries> series(3);
  for (int s = 0; s < 3; ++s) {
    series[s].name = "config <" + std::to_string(s) + ">";
    for (int k = 0; k < 10; ++k) {
      series[s].points.emplace_back(k, std::pow(10.0, -k - s));
    }
  }
  LineChartOptions options;
  options.title = "cost vs iteration";
  options.log_y = true;
  const std::string svg = RenderLineChartSvg(series, options);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  EXPECT_EQ(Count(svg, "<polyline"), 3u);
  for (int s = 0; s < 3; ++s) {
    EXPECT_NE(svg.find("stroke=\"" + SeriesColor(s) + "\""), std::string::npos);
  }
  EXPECT_NE(svg.find("config &lt;2&gt;"), std::string::npos);
  // Log axis: decade labels.
  EXPECT_NE(svg.find(">1e-4<"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(SvgChart, NonFiniteAndNonPositiveLogValuesAreDropped) {
  ChartSeries s;
  s.name = "a";
  s.points = {
      {0, 1.0},  {1, std::numeric_limits<double>::quiet_NaN()}, {2, 0.0},
      {3, -1.0}, {4, std::numeric_limits<double>::infinity()},  {5, 0.5}};
  LineChartOptions options;
  options.log_y = true;
  const std::string svg = RenderLineChartSvg({s}, options);
  const size_t start = svg.find("points=\"");
  ASSERT_NE(start, std::string::npos);
  const std::string points =
      svg.substr(start + 8, svg.find('"', start + 8) - start - 8);
  EXPECT_EQ(Count(points, ","), 2u) << points;
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  // No data at all still renders axes.
  const std::string empty = RenderLineChartSvg({}, LineChartOptions());
  EXPECT_NE(empty.find("<rect"), std::string::npos);
  EXPECT_EQ(empty.find("nan"), std::string::npos);
}

TEST(SvgChart, EqualAxesGiveTheSameScaleOnBothAxes) {
  ChartSeries s;
  s.points = {{0, 0}, {4, 1}};
  LineChartOptions options;
  options.equal_axes = true;
  const std::string svg = RenderLineChartSvg({s}, options);
  const size_t start = svg.find("points=\"") + 8;
  double x0, y0, x1, y1;
  ASSERT_EQ(
      std::sscanf(svg.c_str() + start, "%lf,%lf %lf,%lf", &x0, &y0, &x1, &y1),
      4);
  EXPECT_NEAR((x1 - x0) / 4.0, (y0 - y1) / 1.0, 0.05);
}

TEST(SvgChart, BarChartScalesBarsToTheLargestValue) {
  BarChartOptions options;
  options.title = "time per stage";
  const std::string svg = RenderBarChartSvg({"features", "matching", "broken"},
                                            {2.0, 1.0, -3.0}, options);
  EXPECT_EQ(Count(svg, "fill=\"#2a6fdb\""), 3u);
  const size_t first = svg.find("fill=\"#2a6fdb\"");
  const size_t w1 = svg.rfind("width=\"", first);
  const size_t second = svg.find("fill=\"#2a6fdb\"", first + 1);
  const size_t w2 = svg.rfind("width=\"", second);
  const double width1 = std::atof(svg.c_str() + w1 + 7);
  const double width2 = std::atof(svg.c_str() + w2 + 7);
  EXPECT_NEAR(width1, 2.0 * width2, 0.02);
  std::string error;
  options.width = 10;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("chart.width = 10"), std::string::npos) << error;
}

}  // namespace
}  // namespace bundle
