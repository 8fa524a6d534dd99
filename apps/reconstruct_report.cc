#include "apps/reconstruct_report.h"

#include <algorithm>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "apps/solver_config.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/tsdf/raycast.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

std::string Value(const nlohmann::ordered_json& j) {
  if (j.is_number_float()) return FormatDouble(j.get<double>(), 5);
  if (j.is_string()) return j.get<std::string>();
  return j.dump();
}

void AddCounts(const FilterCounts& c, const std::string& level,
               std::vector<std::string>* labels, std::vector<double>* values) {
  const std::pair<const char*, int> stages[] = {
      {"raw", c.raw},
      {"kabsch", c.kabsch},
      {"degenerate", c.degenerate},
      {"surface_area", c.surface_area},
      {"dense_verify", c.dense_verify}};
  for (const auto& [stage, n] : stages) {
    labels->push_back(level + " " + stage);
    values->push_back(n);
  }
}

}  // namespace

std::vector<ReportImage> RenderReconstructionViews(
    const TsdfVolume& volume, const CameraIntrinsics& camera,
    const std::vector<FrameResult>& frames, int num_views, int num_threads) {
  std::vector<const FrameResult*> valid;
  for (const FrameResult& f : frames) {
    if (f.valid) valid.push_back(&f);
  }
  std::vector<ReportImage> images;
  if (valid.empty() || num_views <= 0 || camera.width <= 0) return images;
  const int width = std::min(camera.width, 320);
  const int height = std::max(
      1, static_cast<int>(std::lround(camera.height * width /
                                      static_cast<double>(camera.width))));
  const CameraIntrinsics small = camera.Scaled(width, height).Undistorted();
  RaycastOptions options;
  options.num_threads = num_threads;
  for (int v = 0; v < num_views; ++v) {
    const size_t k = std::min(valid.size() - 1,
                              valid.size() * (2 * v + 1) / (2 * num_views));
    const FrameResult& frame = *valid[k];
    StatusOr<RaycastImages> cast =
        Raycast(volume, small, frame.world_from_cam, options);
    if (!cast.ok()) continue;
    for (const bool shaded : {false, true}) {
      std::vector<unsigned char> png;
      if (!cv::imencode(".png", shaded ? cast->shaded : cast->color, png)) {
        continue;
      }
      images.push_back({"frame " + std::to_string(frame.index) +
                            (shaded ? " (shaded)" : " (colour)"),
                        std::string(png.begin(), png.end())});
    }
  }
  return images;
}

Status WriteReconstructReport(const std::string& path,
                              const nlohmann::ordered_json& report,
                              const BundlingResult& result,
                              const Trajectory& ground_truth,
                              const Trajectory& estimate,
                              const std::vector<ReportImage>& views) {
  const nlohmann::ordered_json empty = nlohmann::ordered_json::object();
  const auto field = [&](const char* key) -> const nlohmann::ordered_json& {
    return report.contains(key) ? report.at(key) : empty;
  };
  HtmlReport page("bundlekit reconstruct: " + Value(field("sequence")));
  page.AddSection("Summary");
  std::vector<std::pair<std::string, std::string>> facts;
  for (const char* key :
       {"sequence", "format", "camera", "frames", "invalid_frames", "fps"}) {
    if (report.contains(key)) facts.push_back({key, Value(report.at(key))});
  }
  const nlohmann::ordered_json& eval = field("evaluation");
  if (eval.contains("ate")) {
    facts.push_back({"ATE RMSE [m]", Value(eval.at("ate").at("rmse"))});
  }
  if (eval.contains("mesh_accuracy_m")) {
    facts.push_back({"mesh accuracy mean [m]",
                     Value(eval.at("mesh_accuracy_m").at("mean"))});
    facts.push_back({"mesh completeness", Value(eval.at("mesh_completeness"))});
  }
  page.AddKeyValues(facts);

  if (ground_truth.size() >= 2) {
    StatusOr<AteResult> ate = ComputeAte(ground_truth, estimate);
    if (ate.ok()) {
      page.AddSection("Trajectory");
      RpeOptions rpe_options;
      rpe_options.unit = RpeUnit::kFrames;
      StatusOr<RpeResult> rpe = ComputeRpe(ground_truth, estimate, rpe_options);
      AddTrajectoryFigures(ground_truth, estimate, *ate,
                           rpe.ok() ? &*rpe : nullptr, &page);
    }
  }

  page.AddSection("Time per stage");
  std::vector<std::string> labels;
  std::vector<double> seconds;
  double total_s = 0.0;
  for (const auto& [key, value] : field("times").items()) {
    if (!value.is_number()) continue;
    if (key == "total_s") total_s = value.get<double>();
    if (key == "total_s" || key == "bundling_s") continue;
    labels.push_back(key);
    seconds.push_back(value.get<double>());
  }
  page.AddBarChart("Time per stage (total " + FormatDouble(total_s, 4) + " s)",
                   labels, seconds, "seconds");

  page.AddSection("Correspondences kept per filter stage");
  FilterCounts local;
  for (const ChunkSummary& c : result.chunks) {
    local.raw += c.correspondences.counts.raw;
    local.kabsch += c.correspondences.counts.kabsch;
    local.degenerate += c.correspondences.counts.degenerate;
    local.surface_area += c.correspondences.counts.surface_area;
    local.dense_verify += c.correspondences.counts.dense_verify;
  }
  std::vector<std::string> stage_labels;
  std::vector<double> counts;
  AddCounts(local, "local", &stage_labels, &counts);
  AddCounts(result.global.correspondences.counts, "global", &stage_labels,
            &counts);
  page.AddBarChart("Correspondences after each filter stage", stage_labels,
                   counts, "correspondences");

  page.AddSection("Solver convergence");
  std::vector<ChartSeries> series;
  for (size_t k = 0; k < result.global.solves.size(); ++k) {
    series.push_back(ConvergenceSeries("global solve " + std::to_string(k + 1),
                                       result.global.solves[k], false));
  }
  for (size_t k = 0; k < result.refine.solves.size(); ++k) {
    series.push_back(ConvergenceSeries("refine solve " + std::to_string(k + 1),
                                       result.refine.solves[k], false));
  }
  if (series.empty()) {
    page.AddParagraph("No global or refinement solve ran.");
  } else {
    LineChartOptions options;
    options.width = 900;
    options.height = 420;
    options.title = "Cost vs iteration (global keyframe and refinement solves)";
    options.x_label = "iteration";
    options.y_label = "cost";
    options.log_y = true;
    page.AddLineChart(series, options);
  }

  page.AddSection("Reconstruction (ray-cast from the TSDF)");
  if (views.empty()) {
    page.AddParagraph("No views (write_mesh = false or nothing fused).");
  } else {
    page.AddImages(views);
  }
  return page.Write(path);
}

}  // namespace bundle
