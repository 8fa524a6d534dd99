#include "libbundle/eval/trajectory_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "libbundle/eval/svg_chart.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/string_util.h"

namespace bundle {

bool TrajectoryPlotOptions::Validate(std::string* error) const {
  if (width < 200 || height < 150) {
    *error = "plot.width x plot.height = " + std::to_string(width) + " x " +
             std::to_string(height) + "; must be at least 200 x 150";
    return false;
  }
  return true;
}

std::string RenderTrajectoryPlotSvg(const Trajectory& gt, const Trajectory& est,
                                    const AteResult& ate,
                                    const TrajectoryPlotOptions& options) {
  const double w = options.width;
  const double h = options.height;
  const double title_height = options.title.empty() ? 10 : 34;
  std::string svg = SvgHeader(options.width, options.height);
  if (!options.title.empty()) {
    svg += "<text x=\"" + SvgNumber(w / 2) +
           "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" +
           XmlEscape(options.title) + "</text>\n";
  }

  // Left panel: top view.
  std::vector<Vector2d> gt_xy;
  for (const StampedPose& pose : gt) {
    if (pose.valid)
      gt_xy.push_back(pose.world_from_cam.translation().head<2>());
  }
  std::vector<Vector2d> est_xy;
  for (const StampedPose& pose : est) {
    if (!pose.valid) continue;
    est_xy.push_back(
        ate.gt_from_est.Apply(pose.world_from_cam.translation()).head<2>());
  }
  DataRange x;
  DataRange y;
  for (const auto* points : {&gt_xy, &est_xy}) {
    for (const Vector2d& p : *points) {
      x.Add(p.x());
      y.Add(p.y());
    }
  }
  x.Pad(0.08);
  y.Pad(0.08);
  const double panel_top = title_height + 30;
  const double panel_height = h - panel_top - 50;
  const double half = w / 2;
  const double panel_width = half - 100;
  // Equal scales: grow the smaller range to the panel's aspect ratio.
  ChartPanel top_view{75, panel_top, panel_width, panel_height, x, y};
  EqualizeAxes(&top_view);
  DrawAxes(top_view, "x [m]", "y [m]", false, &svg);
  for (const auto& [a, b] : ate.matches) {
    const Vector2d g = gt[a].world_from_cam.translation().head<2>();
    const Vector2d e =
        ate.gt_from_est.Apply(est[b].world_from_cam.translation()).head<2>();
    svg += "<line x1=\"" + SvgNumber(top_view.PixelX(g.x())) + "\" y1=\"" +
           SvgNumber(top_view.PixelY(g.y())) + "\" x2=\"" +
           SvgNumber(top_view.PixelX(e.x())) + "\" y2=\"" +
           SvgNumber(top_view.PixelY(e.y())) +
           "\" stroke=\"#e06060\" stroke-width=\"0.6\"/>\n";
  }
  DrawPolyline(top_view, gt_xy, "#222222", 1.5, false, &svg);
  DrawPolyline(top_view, est_xy, "#2a6fdb", 1.5, false, &svg);
  DrawLegendEntry(top_view.left + 10, panel_top - 10, "#222222", "ground truth",
                  &svg);
  DrawLegendEntry(top_view.left + 130, panel_top - 10, "#2a6fdb",
                  "estimate (aligned)", &svg);
  DrawLegendEntry(top_view.left + 290, panel_top - 10, "#e06060", "difference",
                  &svg);

  // Right panel: ATE per matched frame against time.
  std::vector<Vector2d> errors;
  DataRange time;
  DataRange error;
  const double t0 =
      ate.matches.empty() ? 0.0 : est[ate.matches[0].second].timestamp;
  for (size_t k = 0; k < ate.matches.size(); ++k) {
    const double t = est[ate.matches[k].second].timestamp - t0;
    errors.emplace_back(t, ate.errors[k]);
    time.Add(t);
    error.Add(ate.errors[k]);
  }
  if (time.Empty() || !(time.Size() > 0)) {
    time.min = 0;
    time.max = std::max(1.0, time.Empty() ? 1.0 : time.max);
  }
  error.min = 0;
  if (error.Empty() || !(error.max > 0)) error.max = 1e-3;
  error.max *= 1.1;
  const ChartPanel ate_panel{half + 75,    panel_top, panel_width,
                             panel_height, time,      error};
  DrawAxes(ate_panel, "time [s]", "ATE [m]", false, &svg);
  DrawPolyline(ate_panel, errors, "#2a6fdb", 1.2, false, &svg);
  const double rmse_y = ate_panel.PixelY(ate.translation.rmse);
  svg += "<line x1=\"" + SvgNumber(ate_panel.left) + "\" y1=\"" +
         SvgNumber(rmse_y) + "\" x2=\"" +
         SvgNumber(ate_panel.left + ate_panel.width) + "\" y2=\"" +
         SvgNumber(rmse_y) +
         "\" stroke=\"#d08000\" stroke-width=\"1.2\" "
         "stroke-dasharray=\"6 4\"/>\n";
  DrawLegendEntry(ate_panel.left + 10, panel_top - 10, "#2a6fdb",
                  "ATE per frame", &svg);
  DrawLegendEntry(ate_panel.left + 150, panel_top - 10, "#d08000",
                  "RMSE " + FormatDouble(ate.translation.rmse, 4) + " m", &svg);
  svg += "</svg>\n";
  return svg;
}

Status WriteTrajectoryPlotSvg(const std::string& path, const Trajectory& gt,
                              const Trajectory& est, const AteResult& ate,
                              const TrajectoryPlotOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  return WriteFileAtomically(path,
                             RenderTrajectoryPlotSvg(gt, est, ate, options));
}

}  // namespace bundle
