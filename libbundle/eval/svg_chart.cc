#include "libbundle/eval/svg_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "libbundle/util/validation.h"

namespace bundle {
namespace {

bool ValidSize(const std::string& key, int width, int height,
               std::string* error) {
  if (width >= 200 && height >= 150) return true;
  if (error != nullptr) {
    *error = key + ".width x " + key + ".height = " + std::to_string(width) +
             " x " + std::to_string(height) + "; must be at least 200 x 150";
  }
  return false;
}

std::string PowerLabel(double exponent) {
  const double rounded = std::round(exponent);
  if (std::abs(exponent - rounded) < 1e-9) {
    return "1e" + std::to_string(static_cast<int>(rounded));
  }
  return SvgTickLabel(std::pow(10.0, exponent));
}

}  // namespace

std::string XmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string SvgNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", value);
  return buffer;
}

std::string SvgTickLabel(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g",
                std::abs(value) < 1e-12 ? 0.0 : value);
  return buffer;
}

double NiceStep(double range, int target) {
  if (!(range > 0)) return 1.0;
  const double raw = range / target;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / power;
  const double nice = fraction < 1.5   ? 1
                      : fraction < 3.5 ? 2
                      : fraction < 7.5 ? 5
                                       : 10;
  return nice * power;
}

std::string SeriesColor(int index) {
  static const char* const kPalette[] = {
      "#2a6fdb", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
      "#e377c2", "#17becf", "#7f7f7f", "#bcbd22", "#1f3f7f", "#a05000"};
  const int n = static_cast<int>(sizeof(kPalette) / sizeof(kPalette[0]));
  return kPalette[((index % n) + n) % n];
}

void DataRange::Pad(double fraction) {
  if (Empty()) {
    min = 0;
    max = 1;
  }
  double size = Size();
  if (!(size > 0)) size = std::max(1e-3, std::abs(min) * 0.1);
  const double center = 0.5 * (min + max);
  min = center - 0.5 * size * (1 + fraction);
  max = center + 0.5 * size * (1 + fraction);
}

void EqualizeAxes(ChartPanel* panel) {
  DataRange& x = panel->x;
  DataRange& y = panel->y;
  const double data_aspect = x.Size() / y.Size();
  const double pixel_aspect = panel->width / panel->height;
  if (data_aspect < pixel_aspect) {
    const double grow = y.Size() * pixel_aspect - x.Size();
    x.min -= grow / 2;
    x.max += grow / 2;
  } else {
    const double grow = x.Size() / pixel_aspect - y.Size();
    y.min -= grow / 2;
    y.max += grow / 2;
  }
}

void DrawAxes(const ChartPanel& panel, const std::string& x_label,
              const std::string& y_label, bool log_y, std::string* svg) {
  *svg += "<rect x=\"" + SvgNumber(panel.left) + "\" y=\"" +
          SvgNumber(panel.top) + "\" width=\"" + SvgNumber(panel.width) +
          "\" height=\"" + SvgNumber(panel.height) +
          "\" fill=\"white\" stroke=\"#444\"/>\n";
  const double step_x = NiceStep(panel.x.Size(), 6);
  const double first_x = std::ceil(panel.x.min / step_x);
  for (int k = 0; k < 40; ++k) {
    const double v = (first_x + k) * step_x;
    if (v > panel.x.max + 1e-9 * step_x) break;
    const double px = panel.PixelX(v);
    *svg += "<line x1=\"" + SvgNumber(px) + "\" y1=\"" + SvgNumber(panel.top) +
            "\" x2=\"" + SvgNumber(px) + "\" y2=\"" +
            SvgNumber(panel.top + panel.height) +
            "\" stroke=\"#e4e4e4\" stroke-width=\"1\"/>\n";
    *svg += "<text x=\"" + SvgNumber(px) + "\" y=\"" +
            SvgNumber(panel.top + panel.height + 16) +
            "\" text-anchor=\"middle\">" + SvgTickLabel(v) + "</text>\n";
  }
  // A log axis gets ticks at whole decades when it spans at least two, else
  // evenly spaced in log units (labelled with their values).
  const double step_y = log_y && panel.y.Size() >= 2.0
                            ? std::max(1.0, NiceStep(panel.y.Size(), 6))
                            : NiceStep(panel.y.Size(), 6);
  const double first_y = std::ceil(panel.y.min / step_y);
  for (int k = 0; k < 40; ++k) {
    const double v = (first_y + k) * step_y;
    if (v > panel.y.max + 1e-9 * step_y) break;
    const double py = panel.PixelY(v);
    *svg += "<line x1=\"" + SvgNumber(panel.left) + "\" y1=\"" + SvgNumber(py) +
            "\" x2=\"" + SvgNumber(panel.left + panel.width) + "\" y2=\"" +
            SvgNumber(py) + "\" stroke=\"#e4e4e4\" stroke-width=\"1\"/>\n";
    *svg += "<text x=\"" + SvgNumber(panel.left - 6) + "\" y=\"" +
            SvgNumber(py + 4) + "\" text-anchor=\"end\">" +
            (log_y ? PowerLabel(v) : SvgTickLabel(v)) + "</text>\n";
  }
  *svg += "<text x=\"" + SvgNumber(panel.left + panel.width / 2) + "\" y=\"" +
          SvgNumber(panel.top + panel.height + 34) +
          "\" text-anchor=\"middle\">" + XmlEscape(x_label) + "</text>\n";
  const double ly = panel.top + panel.height / 2;
  const double lx = panel.left - panel.y_label_offset;
  *svg += "<text x=\"" + SvgNumber(lx) + "\" y=\"" + SvgNumber(ly) +
          "\" text-anchor=\"middle\" transform=\"rotate(-90 " + SvgNumber(lx) +
          " " + SvgNumber(ly) + ")\">" + XmlEscape(y_label) + "</text>\n";
}

void DrawPolyline(const ChartPanel& panel, const std::vector<Vector2d>& points,
                  const std::string& color, double width, bool dashed,
                  std::string* svg) {
  if (points.empty()) return;
  *svg += "<polyline fill=\"none\" stroke=\"" + color + "\" stroke-width=\"" +
          SvgNumber(width) + "\" stroke-linejoin=\"round\"" +
          (dashed ? " stroke-dasharray=\"6 4\"" : "") + " points=\"";
  for (const Vector2d& p : points) {
    *svg += SvgNumber(panel.PixelX(p.x())) + "," +
            SvgNumber(panel.PixelY(p.y())) + " ";
  }
  *svg += "\"/>\n";
}

void DrawLegendEntry(double x, double y, const std::string& color,
                     const std::string& text, std::string* svg) {
  *svg += "<line x1=\"" + SvgNumber(x) + "\" y1=\"" + SvgNumber(y - 4) +
          "\" x2=\"" + SvgNumber(x + 22) + "\" y2=\"" + SvgNumber(y - 4) +
          "\" stroke=\"" + color + "\" stroke-width=\"2\"/>\n";
  *svg += "<text x=\"" + SvgNumber(x + 28) + "\" y=\"" + SvgNumber(y) + "\">" +
          XmlEscape(text) + "</text>\n";
}

std::string SvgHeader(int width, int height) {
  const std::string w = std::to_string(width);
  const std::string h = std::to_string(height);
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
         w + "\" height=\"" + h + "\" viewBox=\"0 0 " + w + " " + h +
         "\" font-family=\"sans-serif\" font-size=\"12\">\n"
         "<rect width=\"100%\" height=\"100%\" fill=\"#fafafa\"/>\n";
}

bool LineChartOptions::Validate(std::string* error) const {
  return ValidSize("chart", width, height, error);
}

std::string RenderLineChartSvg(const std::vector<ChartSeries>& series,
                               const LineChartOptions& options) {
  // Finite data (log10 of y on a log axis).
  std::vector<std::vector<Vector2d>> data(series.size());
  ChartPanel panel;
  for (size_t s = 0; s < series.size(); ++s) {
    for (const Vector2d& p : series[s].points) {
      double y = p.y();
      if (options.log_y) {
        if (!(y > 0)) continue;
        y = std::log10(y);
      }
      if (!std::isfinite(p.x()) || !std::isfinite(y)) continue;
      data[s].emplace_back(p.x(), y);
      panel.x.Add(p.x());
      panel.y.Add(y);
    }
  }
  const double title_height = options.title.empty() ? 8 : 30;
  // Legend rows of up to three entries.
  const int legend_rows = static_cast<int>((series.size() + 2) / 3);
  panel.left = 100;
  panel.y_label_offset = 86;
  panel.top = title_height + 18 * legend_rows + 10;
  panel.width = options.width - panel.left - 20;
  panel.height = std::max(40.0, options.height - panel.top - 48);
  if (options.y_from_zero && !options.log_y) {
    panel.y.Add(0.0);
    panel.y.Pad(0.08);
    panel.y.min = 0.0;
  } else {
    panel.y.Pad(0.08);
  }
  if (options.equal_axes) {
    panel.x.Pad(0.08);
    EqualizeAxes(&panel);
  } else if (panel.x.Empty() || !(panel.x.Size() > 0)) {
    panel.x.Pad(0.08);
  }

  std::string svg = SvgHeader(options.width, options.height);
  if (!options.title.empty()) {
    svg += "<text x=\"" + SvgNumber(options.width / 2.0) +
           "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" +
           XmlEscape(options.title) + "</text>\n";
  }
  DrawAxes(panel, options.x_label, options.y_label, options.log_y, &svg);
  const double legend_width = (panel.width - 10) / 3.0;
  for (size_t s = 0; s < series.size(); ++s) {
    const std::string color = series[s].color.empty()
                                  ? SeriesColor(static_cast<int>(s))
                                  : series[s].color;
    DrawPolyline(panel, data[s], color, 1.6, series[s].dashed, &svg);
    if (series[s].markers) {
      for (const Vector2d& p : data[s]) {
        svg += "<circle cx=\"" + SvgNumber(panel.PixelX(p.x())) + "\" cy=\"" +
               SvgNumber(panel.PixelY(p.y())) + "\" r=\"2.5\" fill=\"" + color +
               "\"/>\n";
      }
    }
    const int row = static_cast<int>(s / 3);
    const int column = static_cast<int>(s % 3);
    DrawLegendEntry(panel.left + 10 + column * legend_width,
                    title_height + 14 + 18 * row, color, series[s].name, &svg);
  }
  svg += "</svg>\n";
  return svg;
}

bool BarChartOptions::Validate(std::string* error) const {
  if (width < 200) {
    return ValidationError(error, "chart.width", width, "must be >= 200");
  }
  if (bar_height < 4) {
    return ValidationError(error, "chart.bar_height", bar_height,
                           "must be >= 4");
  }
  return true;
}

std::string RenderBarChartSvg(const std::vector<std::string>& labels,
                              const std::vector<double>& values,
                              const BarChartOptions& options) {
  const size_t n = std::min(labels.size(), values.size());
  const double title_height = options.title.empty() ? 8 : 30;
  const double label_width = 190;
  const double value_width = 90;
  const double bar_area = options.width - label_width - value_width - 10;
  double max_value = 0.0;
  for (size_t k = 0; k < n; ++k) {
    if (std::isfinite(values[k])) max_value = std::max(max_value, values[k]);
  }
  const double row = options.bar_height + 6;
  const int height =
      static_cast<int>(title_height + row * std::max<size_t>(n, 1) + 30);
  std::string svg = SvgHeader(options.width, height);
  if (!options.title.empty()) {
    svg += "<text x=\"" + SvgNumber(options.width / 2.0) +
           "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" +
           XmlEscape(options.title) + "</text>\n";
  }
  for (size_t k = 0; k < n; ++k) {
    const double v =
        std::isfinite(values[k]) && values[k] > 0 ? values[k] : 0.0;
    const double y = title_height + 4 + row * k;
    const double w = max_value > 0 ? v / max_value * bar_area : 0.0;
    svg += "<text x=\"" + SvgNumber(label_width - 8) + "\" y=\"" +
           SvgNumber(y + options.bar_height * 0.7) + "\" text-anchor=\"end\">" +
           XmlEscape(labels[k]) + "</text>\n";
    svg += "<rect x=\"" + SvgNumber(label_width) + "\" y=\"" + SvgNumber(y) +
           "\" width=\"" + SvgNumber(std::max(w, 1.0)) + "\" height=\"" +
           std::to_string(options.bar_height) + "\" fill=\"" + options.color +
           "\"/>\n";
    svg += "<text x=\"" + SvgNumber(label_width + w + 6) + "\" y=\"" +
           SvgNumber(y + options.bar_height * 0.7) + "\">" +
           SvgTickLabel(std::isfinite(values[k]) ? values[k] : 0.0) +
           "</text>\n";
  }
  svg += "<text x=\"" + SvgNumber(label_width + bar_area / 2) + "\" y=\"" +
         SvgNumber(height - 8) + "\" text-anchor=\"middle\" fill=\"#555\">" +
         XmlEscape(options.value_label) + "</text>\n";
  svg += "</svg>\n";
  return svg;
}

}  // namespace bundle
