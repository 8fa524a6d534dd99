#include "libbundle/eval/html_report.h"

#include <algorithm>
#include <cstdio>
#include <tuple>

#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

constexpr char kStyle[] =
    "body{font-family:sans-serif;margin:24px;color:#222;background:#fff;}"
    "h1{font-size:22px;}h2{font-size:18px;margin-top:28px;"
    "border-bottom:1px solid #ccc;}"
    "table{border-collapse:collapse;margin:8px 0;font-size:13px;"
    "display:block;overflow-x:auto;max-width:100%;}"
    "td,th{border:1px solid #ccc;padding:3px 8px;text-align:left;}"
    "th{background:#f0f0f0;}"
    "figure{display:inline-block;margin:8px 12px 8px 0;vertical-align:top;}"
    "figcaption{font-size:12px;color:#555;max-width:640px;}"
    "img{border:1px solid #ccc;}";

std::string Stats(const ErrorStats& s, double scale) {
  return FormatDouble(s.rmse * scale, 4) + " / " +
         FormatDouble(s.mean * scale, 4) + " / " +
         FormatDouble(s.median * scale, 4) + " / " +
         FormatDouble(s.max * scale, 4);
}

}  // namespace

std::string Base64Encode(std::string_view bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const size_t rest = bytes.size() - i;
  if (rest > 0) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (rest == 2) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string HtmlEscape(const std::string& text) {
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
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

HtmlReport::HtmlReport(std::string title) : title_(std::move(title)) {}

void HtmlReport::AddSection(const std::string& heading) {
  body_ += "<h2>" + HtmlEscape(heading) + "</h2>\n";
}

void HtmlReport::AddParagraph(const std::string& text) {
  body_ += "<p>" + HtmlEscape(text) + "</p>\n";
}

void HtmlReport::AddKeyValues(
    const std::vector<std::pair<std::string, std::string>>& rows) {
  body_ += "<table>\n";
  for (const auto& [key, value] : rows) {
    body_ += "<tr><th>" + HtmlEscape(key) + "</th><td>" + HtmlEscape(value) +
             "</td></tr>\n";
  }
  body_ += "</table>\n";
}

void HtmlReport::AddTable(const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows) {
  body_ += "<table>\n<tr>";
  for (const std::string& h : header) body_ += "<th>" + HtmlEscape(h) + "</th>";
  body_ += "</tr>\n";
  for (const std::vector<std::string>& row : rows) {
    body_ += "<tr>";
    for (size_t c = 0; c < std::max(header.size(), row.size()); ++c) {
      body_ += "<td>" + (c < row.size() ? HtmlEscape(row[c]) : "") + "</td>";
    }
    body_ += "</tr>\n";
  }
  body_ += "</table>\n";
}

void HtmlReport::AddSvg(const std::string& svg, const std::string& caption) {
  std::string inline_svg = svg;
  if (inline_svg.rfind("<?xml", 0) == 0) {
    const size_t end = inline_svg.find("?>");
    inline_svg = end == std::string::npos ? "" : inline_svg.substr(end + 2);
    while (!inline_svg.empty() && inline_svg[0] == '\n') inline_svg.erase(0, 1);
  }
  body_ += "<figure>\n" + inline_svg;
  if (!caption.empty()) {
    body_ += "<figcaption>" + HtmlEscape(caption) + "</figcaption>\n";
  }
  body_ += "</figure>\n";
  ++num_figures_;
}

void HtmlReport::AddLineChart(const std::vector<ChartSeries>& series,
                              const LineChartOptions& options,
                              const std::string& caption) {
  AddSvg(RenderLineChartSvg(series, options), caption);
}

void HtmlReport::AddBarChart(const std::string& title,
                             const std::vector<std::string>& labels,
                             const std::vector<double>& values,
                             const std::string& value_label) {
  BarChartOptions options;
  options.title = title;
  options.value_label = value_label;
  AddSvg(RenderBarChartSvg(labels, values, options), "");
}

void HtmlReport::AddImages(const std::vector<ReportImage>& images) {
  body_ += "<div>\n";
  for (const ReportImage& image : images) {
    body_ += "<figure><img alt=\"" + HtmlEscape(image.caption) +
             "\" src=\"data:image/png;base64," + Base64Encode(image.png) +
             "\"/><figcaption>" + HtmlEscape(image.caption) +
             "</figcaption></figure>\n";
    ++num_images_;
  }
  body_ += "</div>\n";
}

std::string HtmlReport::Render() const {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta "
         "charset=\"utf-8\">\n<title>" +
         HtmlEscape(title_) + "</title>\n<style>" + kStyle +
         "</style>\n</head>\n<body>\n<h1>" + HtmlEscape(title_) + "</h1>\n" +
         body_ + "</body>\n</html>\n";
}

Status HtmlReport::Write(const std::string& path) const {
  return WriteFileAtomically(path, Render());
}

void AddTrajectoryFigures(const Trajectory& gt, const Trajectory& est,
                          const AteResult& ate, const RpeResult* rpe,
                          HtmlReport* report) {
  std::vector<std::pair<std::string, std::string>> rows = {
      {"matched poses", std::to_string(ate.matches.size())},
      {"ATE rmse / mean / median / max [cm]", Stats(ate.translation, 100.0)}};
  if (rpe != nullptr) {
    rows.push_back({"RPE translation rmse / mean / median / max [cm]",
                    Stats(rpe->translation, 100.0)});
    rows.push_back({"RPE rotation rmse / mean / median / max [deg]",
                    Stats(rpe->rotation, 1.0)});
  }
  report->AddKeyValues(rows);

  // Views: ground truth and aligned estimate, plane (a, b) of the world.
  for (const auto& [a, b, name] :
       {std::make_tuple(0, 1, std::string("Top view (x-y)")),
        std::make_tuple(0, 2, std::string("Side view (x-z)"))}) {
    ChartSeries truth{"ground truth", "#222222", {}, false, false};
    ChartSeries estimate{"estimate (ATE-aligned)", "#2a6fdb", {}, false, false};
    for (const StampedPose& p : gt) {
      if (!p.valid) continue;
      const Vector3d t = p.world_from_cam.translation();
      truth.points.emplace_back(t[a], t[b]);
    }
    for (const StampedPose& p : est) {
      if (!p.valid) continue;
      const Vector3d t = ate.gt_from_est.Apply(p.world_from_cam.translation());
      estimate.points.emplace_back(t[a], t[b]);
    }
    LineChartOptions options;
    options.width = 460;
    options.height = 400;
    options.title = name;
    options.x_label = "x [m]";
    options.y_label = b == 1 ? "y [m]" : "z [m]";
    options.equal_axes = true;
    report->AddLineChart({truth, estimate}, options);
  }

  const double t0 =
      ate.matches.empty() ? 0.0 : est[ate.matches[0].second].timestamp;
  ChartSeries ate_series{"ATE per frame", "#2a6fdb", {}, false, false};
  for (size_t k = 0; k < ate.matches.size(); ++k) {
    ate_series.points.emplace_back(est[ate.matches[k].second].timestamp - t0,
                                   ate.errors[k]);
  }
  ChartSeries rmse{"RMSE", "#d08000", {}, true, false};
  if (!ate_series.points.empty()) {
    rmse.points = {{ate_series.points.front().x(), ate.translation.rmse},
                   {ate_series.points.back().x(), ate.translation.rmse}};
  }
  LineChartOptions ate_options;
  ate_options.title = "ATE per frame";
  ate_options.x_label = "time [s]";
  ate_options.y_label = "ATE [m]";
  ate_options.y_from_zero = true;
  report->AddLineChart({ate_series, rmse}, ate_options);

  if (rpe != nullptr) {
    ChartSeries translation{"RPE translation", "#2ca02c", {}, false, false};
    for (const RpePair& pair : rpe->pairs) {
      translation.points.emplace_back(est[pair.est_i].timestamp - t0,
                                      pair.translation_error);
    }
    LineChartOptions rpe_options;
    rpe_options.title = "RPE per pair";
    rpe_options.x_label = "time [s]";
    rpe_options.y_label = "RPE translation [m]";
    rpe_options.y_from_zero = true;
    report->AddLineChart({translation}, rpe_options);
  }
}

}  // namespace bundle
