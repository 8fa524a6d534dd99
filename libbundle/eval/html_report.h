// One self-contained HTML page per run (report.html beside report.json, for
// reconstruct, compare and eval): inline SVG charts (svg_chart.h), tables
// and PNG images inlined as base64 data URIs; one <style> block, no scripts,
// no fonts, no network references. The page is built in order:
//
//   HtmlReport report("bundlekit reconstruct: fr1/xyz");
//   report.AddSection("Trajectory");
//   AddTrajectoryFigures(gt, est, ate, &rpe, &report);
//   report.AddBarChart("Time per stage", labels, seconds, "seconds");
//   report.AddImages({{"view 1", png_bytes}});
//   BUNDLE_RETURN_IF_ERROR(report.Write(out + "/report.html"));
//
// Every text given is HTML-escaped. The library does not render images
// itself (it must not depend on tsdf): callers pass encoded PNG bytes.
#ifndef LIBBUNDLE_EVAL_HTML_REPORT_H_
#define LIBBUNDLE_EVAL_HTML_REPORT_H_

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "libbundle/eval/svg_chart.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/status.h"

namespace bundle {

// Base64 (RFC 4648 alphabet, '=' padding, no line breaks).
std::string Base64Encode(std::string_view bytes);

struct ReportImage {
  std::string caption;
  std::string png;  // the bytes of a PNG file
};

class HtmlReport {
 public:
  explicit HtmlReport(std::string title);

  // <h2> heading.
  void AddSection(const std::string& heading);
  // A paragraph of plain text.
  void AddParagraph(const std::string& text);
  // A two-column table of names and values.
  void AddKeyValues(
      const std::vector<std::pair<std::string, std::string>>& rows);
  // A table with a header row; short rows are padded with empty cells.
  void AddTable(const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows);
  // An SVG document (e.g. from RenderLineChartSvg) inlined as a figure; its
  // XML declaration is dropped.
  void AddSvg(const std::string& svg, const std::string& caption);
  void AddLineChart(const std::vector<ChartSeries>& series,
                    const LineChartOptions& options,
                    const std::string& caption = "");
  void AddBarChart(const std::string& title,
                   const std::vector<std::string>& labels,
                   const std::vector<double>& values,
                   const std::string& value_label);
  // PNG images side by side, as data URIs.
  void AddImages(const std::vector<ReportImage>& images);

  // Number of figures (SVG charts) and images added so far.
  int num_figures() const { return num_figures_; }
  int num_images() const { return num_images_; }

  // The whole page.
  std::string Render() const;
  // Render() written atomically.
  Status Write(const std::string& path) const;

 private:
  std::string title_;
  std::string body_;
  int num_figures_ = 0;
  int num_images_ = 0;
};

// "&", "<", ">", '"', "'" as entities.
std::string HtmlEscape(const std::string& text);

// The trajectory figures of an evaluation: top view (x-y) and side view
// (x-z) of the ground truth and the ATE-aligned estimate (equal axis
// scales), the ATE of every matched frame against time, and, when rpe is not
// null, the translational RPE of every pair against the time of its first
// frame; with a table of the ATE and RPE statistics. `ate` must come from
// ComputeAte(gt, est) and `rpe` from ComputeRpe(gt, est).
void AddTrajectoryFigures(const Trajectory& gt, const Trajectory& est,
                          const AteResult& ate, const RpeResult* rpe,
                          HtmlReport* report);

}  // namespace bundle

#endif  // LIBBUNDLE_EVAL_HTML_REPORT_H_
