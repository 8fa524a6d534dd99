#include "libbundle/controllers/comparison_report.h"

#include <algorithm>
#include <sstream>

#include "libbundle/controllers/report_json.h"
#include "libbundle/eval/html_report.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text)
    quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

// The convergence charts: cost against iteration, then against time.
std::vector<std::string> ConvergenceSvgs(const ComparisonResult& result) {
  std::vector<std::string> svgs;
  for (const bool by_time : {false, true}) {
    std::vector<ChartSeries> series;
    for (const ComparisonRow& row : result.rows) {
      series.push_back(
          ConvergenceSeries(row.config.name, row.summary, by_time));
    }
    LineChartOptions options;
    options.width = 900;
    options.height = 420;
    options.title = by_time ? "Cost vs time" : "Cost vs iteration";
    options.x_label = by_time ? "time [s]" : "iteration";
    options.y_label = "cost";
    options.log_y = true;
    svgs.push_back(RenderLineChartSvg(series, options));
  }
  return svgs;
}

void AddProblemSection(const ComparisonResult& result, HtmlReport* report) {
  const ComparisonProblem& p = result.problem;
  report->AddSection("Problem");
  std::vector<std::pair<std::string, std::string>> facts = {
      {"input", p.source + (p.from_file ? " (problem file)" : " (sequence)")},
      {"poses", std::to_string(p.problem.NumPoses())},
      {"sparse correspondences", std::to_string(p.problem.sparse().size())},
      {"dense pairs", std::to_string(p.problem.dense_pairs().size())}};
  if (!p.from_file) {
    facts.push_back({"bundling time [s]", FormatDouble(p.bundling_s, 4)});
  }
  if (result.initial.ate_ok) {
    facts.push_back({"initial keyframe ATE RMSE [m]",
                     FormatDouble(result.initial.ate.translation.rmse, 4)});
  }
  for (const ComparisonReference& ref : result.references) {
    facts.push_back({"reference (loss " + ref.loss + ")", ref.summary.message});
  }
  report->AddKeyValues(facts);
}

// Bar charts of time and ATE, and the trajectory of the config with the
// lowest final cost.
void AddPerConfigCharts(const ComparisonResult& result, HtmlReport* report) {
  std::vector<std::string> labels;
  std::vector<double> times;
  for (const ComparisonRow& r : result.rows) {
    labels.push_back(r.config.name);
    times.push_back(r.summary.total_time_s);
  }
  report->AddBarChart("Solve time per config", labels, times, "seconds");
  if (!result.problem.has_ground_truth) return;
  std::vector<double> ates;
  for (const ComparisonRow& r : result.rows) {
    ates.push_back(r.errors.ate_ok ? r.errors.ate.translation.rmse : 0.0);
  }
  report->AddBarChart("Keyframe ATE RMSE per config", labels, ates, "metres");
  const ComparisonRow* best = &result.rows[0];
  for (const ComparisonRow& r : result.rows) {
    if (r.summary.final_cost < best->summary.final_cost) best = &r;
  }
  if (!best->errors.ate_ok) return;
  report->AddSection("Keyframe trajectory: " + best->config.name +
                     " (lowest final cost)");
  AddTrajectoryFigures(
      result.ValidGroundTruth(), result.Stamped(best->poses), best->errors.ate,
      best->errors.rpe_ok ? &best->errors.rpe : nullptr, report);
}

}  // namespace

std::string TerminalTable(const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width(header.size());
  for (size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      width[c] = std::max(width[c], row[c].size());
    }
  }
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& cells) {
    for (size_t c = 0; c < cells.size(); ++c) {
      out << (c ? "  " : "") << cells[c]
          << std::string(width[c] - cells[c].size(), ' ');
    }
    out << "\n";
  };
  line(header);
  for (const auto& row : rows) line(row);
  return out.str();
}

std::string MarkdownTable(const std::vector<std::string>& header,
                          const std::vector<std::vector<std::string>>& rows) {
  std::string out = "|";
  for (const std::string& h : header) out += " " + h + " |";
  out += "\n|";
  for (size_t c = 0; c < header.size(); ++c) out += c < 2 ? "---|" : "---:|";
  out += "\n";
  for (const auto& row : rows) {
    out += "|";
    for (const std::string& cell : row) {
      std::string escaped;
      for (char c : cell)
        escaped += c == '|' ? std::string("\\|") : std::string(1, c);
      out += " " + escaped + " |";
    }
    out += "\n";
  }
  return out;
}

std::string CsvTable(const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  for (size_t c = 0; c < header.size(); ++c) {
    out += (c ? "," : "") + CsvField(header[c]);
  }
  out += "\n";
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      out += (c ? "," : "") + CsvField(row[c]);
    }
    out += "\n";
  }
  return out;
}

Status WriteComparisonFiles(const ComparisonResult& result,
                            const std::string& folder) {
  const std::vector<std::string> header = result.TableHeader();
  const std::vector<std::vector<std::string>> cells = result.TableCells();
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(folder, "compare.md"),
                                             MarkdownTable(header, cells)));
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(folder, "compare.csv"),
                                             CsvTable(header, cells)));
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(folder, "compare.json"),
                                             result.ToJson().dump(2) + "\n"));
  for (const ComparisonRow& r : result.rows) {
    BUNDLE_RETURN_IF_ERROR(WriteTumTrajectory(
        JoinPath(JoinPath(folder, "poses"), r.config.name + ".txt"),
        result.Stamped(r.poses)));
  }
  const std::vector<std::string> svgs = ConvergenceSvgs(result);
  BUNDLE_RETURN_IF_ERROR(
      WriteFileAtomically(JoinPath(folder, "cost_vs_iteration.svg"), svgs[0]));
  BUNDLE_RETURN_IF_ERROR(
      WriteFileAtomically(JoinPath(folder, "cost_vs_time.svg"), svgs[1]));

  HtmlReport report("bundlekit compare: " + result.problem.source);
  AddProblemSection(result, &report);
  report.AddSection("Results");
  report.AddTable(header, cells);
  report.AddSection("Convergence");
  report.AddSvg(svgs[0], "cost after each accepted iteration");
  report.AddSvg(svgs[1], "cost against cumulative wall time");
  AddPerConfigCharts(result, &report);
  return report.Write(JoinPath(folder, "report.html"));
}

}  // namespace bundle
