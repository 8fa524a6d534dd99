// Self-contained SVG charts (no scripts, fonts or external references) for
// the plots of the reports (html_report.h) and trajectory_plot.h: the
// drawing primitives they share (axes with 1-2-5 ticks, polylines, legend
// entries) and two charts built on them, a line chart (one curve per series,
// optional log y axis, optional equal axis scales for top/side views) and a
// horizontal bar chart (times per stage, counts per filter stage).
//
// Coordinates are written with two decimals; non-finite data points are
// dropped (a log axis also drops values <= 0), so the output never contains
// "nan" or "inf".
#ifndef LIBBUNDLE_EVAL_SVG_CHART_H_
#define LIBBUNDLE_EVAL_SVG_CHART_H_

#include <limits>
#include <string>
#include <vector>

#include "libbundle/geometry/eigen_types.h"

namespace bundle {

// "&", "<", ">", '"' as XML entities.
std::string XmlEscape(const std::string& text);
// A pixel coordinate: "%.2f".
std::string SvgNumber(double value);
// A tick label: "%.6g", with values below 1e-12 in magnitude shown as 0.
std::string SvgTickLabel(double value);
// 1, 2 or 5 times a power of ten, giving about `target` steps over `range`.
double NiceStep(double range, int target);
// The k-th colour of a fixed palette of distinguishable colours ("#rrggbb"),
// cycling.
std::string SeriesColor(int index);

struct DataRange {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (v < min) min = v;
    if (v > max) max = v;
  }
  bool Empty() const { return !(max >= min); }
  double Size() const { return max - min; }
  // Widens by `fraction` of the size around the centre; an empty range
  // becomes [0, 1], a single value a small interval around it.
  void Pad(double fraction);
};

// Maps data coordinates into a pixel rectangle (y up).
struct ChartPanel {
  double left = 0, top = 0, width = 0, height = 0;  // pixels
  DataRange x, y;                                   // data
  // Distance of the rotated y-axis label left of the panel, pixels.
  double y_label_offset = 52;
  double PixelX(double v) const {
    return left + (v - x.min) / x.Size() * width;
  }
  double PixelY(double v) const {
    return top + height - (v - y.min) / y.Size() * height;
  }
};

// Grows the smaller of the panel's ranges so one data unit is as many pixels
// on x as on y.
void EqualizeAxes(ChartPanel* panel);

// White plot area with a frame, grid lines and tick labels, axis labels.
// With log_y the y range is in log10 units and tick labels show 10^k.
void DrawAxes(const ChartPanel& panel, const std::string& x_label,
              const std::string& y_label, bool log_y, std::string* svg);
// A polyline through `points` (data coordinates); nothing when empty.
void DrawPolyline(const ChartPanel& panel, const std::vector<Vector2d>& points,
                  const std::string& color, double width, bool dashed,
                  std::string* svg);
// A short line in `color` and its text, at pixel (x, y) (text baseline).
void DrawLegendEntry(double x, double y, const std::string& color,
                     const std::string& text, std::string* svg);
// "<?xml ...><svg ...>" with a light background; close with "</svg>\n".
std::string SvgHeader(int width, int height);

struct ChartSeries {
  std::string name;              // legend text
  std::string color;             // "" = SeriesColor(position)
  std::vector<Vector2d> points;  // data (x, y)
  bool dashed = false;
  bool markers = false;  // a dot at every point
};

struct LineChartOptions {
  int width = 640;   // pixels
  int height = 360;  // pixels
  std::string title;
  std::string x_label;
  std::string y_label;
  // Logarithmic y axis (values <= 0 are dropped).
  bool log_y = false;
  // One data unit the same length on both axes (trajectory views).
  bool equal_axes = false;
  // Start the y axis at 0 (error plots).
  bool y_from_zero = false;

  // "chart.width x chart.height = W x H; must be at least 200 x 150".
  bool Validate(std::string* error) const;
};

// A line chart of every series with a legend above the plot. A chart with
// no finite point still renders (empty axes).
std::string RenderLineChartSvg(const std::vector<ChartSeries>& series,
                               const LineChartOptions& options);

struct BarChartOptions {
  int width = 640;  // pixels
  int bar_height = 22;
  std::string title;
  std::string value_label;  // e.g. "seconds"
  std::string color = "#2a6fdb";

  bool Validate(std::string* error) const;
};

// Horizontal bars, one per (label, value), value printed at the bar's end;
// negative and non-finite values are drawn as 0.
std::string RenderBarChartSvg(const std::vector<std::string>& labels,
                              const std::vector<double>& values,
                              const BarChartOptions& options);

}  // namespace bundle

#endif  // LIBBUNDLE_EVAL_SVG_CHART_H_
