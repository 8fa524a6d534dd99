// The controller of `bundlekit eval`: ATE / RPE of an estimated trajectory
// against ground truth exactly as TUM's evaluate_ate.py / evaluate_rpe.py
// define them, and mesh accuracy / completeness (the mesh mapped by the
// alignment of the trajectory's views when both are given). The result is
// the command's text table, report.json (ToJson-style value `json`), the
// report page and the SVG plot.
#ifndef LIBBUNDLE_CONTROLLERS_EVALUATION_CONTROLLER_H_
#define LIBBUNDLE_CONTROLLERS_EVALUATION_CONTROLLER_H_

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "libbundle/eval/html_report.h"
#include "libbundle/eval/mesh_eval.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/geometry/alignment.h"
#include "libbundle/util/status.h"

namespace bundle {

// Fewer matched poses than this get a warning: the alignment absorbs them.
constexpr size_t kMinMeaningfulPoses = 4;

struct EvaluationOptions {
  // Trajectories (both or neither): TUM or Redwood .log files.
  std::string gt;
  std::string est;
  std::string format = "auto";  // tum, log, or auto (by extension)
  AteOptions ate;
  // The RPE deltas; a failing one is an error when explicit_delta (or
  // all_pairs), else reported as not available.
  std::vector<RpeOptions> rpe;
  bool explicit_delta = false;
  // The SVG plot's path ("": none); the caller writes plot_svg there.
  std::string plot;
  // Meshes (both or neither): PLY files.
  std::string mesh;
  std::string gt_mesh;
  MeshEvalOptions mesh_eval;
  bool mesh_as_is = false;  // no alignment of the mesh by the trajectory's

  bool trajectories() const { return !gt.empty() || !est.empty(); }
  bool meshes() const { return !mesh.empty() || !gt_mesh.empty(); }
  // Something to evaluate, the pairs complete, --plot with trajectories,
  // and every option struct valid; the message names the option.
  bool Validate(std::string* error) const;
};

struct EvaluationResult {
  nlohmann::json json;  // report.json: ground_truth, estimate, ate, rpe,
                        // plot, mesh (as evaluated)
  std::string text;     // the table printed
  HtmlReport report{""};
  std::string plot_svg;  // with options.plot
};

// Warnings as they are found (stderr).
class EvaluationObserver {
 public:
  virtual ~EvaluationObserver() = default;
  virtual void OnWarning(const std::string& warning) {}
};

class EvaluationController {
 public:
  explicit EvaluationController(const EvaluationOptions& options)
      : options_(options) {}

  // InvalidArgument for invalid options; the readers' errors; ATE's; an
  // explicit RPE delta's; DataError when the mesh evaluation fails.
  StatusOr<EvaluationResult> Run(EvaluationObserver* observer) const;

 private:
  // Fills the trajectory part; *gt_from_est is the alignment of the views.
  Status EvaluateTrajectories(EvaluationObserver* observer,
                              EvaluationResult* result,
                              std::optional<Similarity>* gt_from_est) const;
  Status EvaluateMeshes(const std::optional<Similarity>& gt_from_est,
                        EvaluationResult* out) const;

  const EvaluationOptions options_;
};

}  // namespace bundle

#endif  // LIBBUNDLE_CONTROLLERS_EVALUATION_CONTROLLER_H_
