// The controller of DESIGN.md's job 2 (`bundlekit compare`): one bundling
// problem solved with every solver config from the same start.
//
//   a problem (BuildComparisonProblem: the bundling pipeline's global
//   keyframe problem with the keyframes' INITIAL, chained, poses; or
//   ReadComparisonProblem: a BundleProblem file, its poses as the start)
//   -> a reference solve per distinct robust loss among the configs
//   (bundling/problem/bundle_reference.h: Levenberg-Marquardt + CHOLMOD to
//   convergence, then with the dense association frozen)
//   -> every config from the start, each evaluated against ground truth.
//
// The result is a value (ComparisonResult): its table (TableHeader,
// TableCells, the flag of each row and why), and ToJson, compare.json.
// comparison_report.h writes it as files.
#ifndef LIBBUNDLE_CONTROLLERS_COMPARISON_CONTROLLER_H_
#define LIBBUNDLE_CONTROLLERS_COMPARISON_CONTROLLER_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "libbundle/bundling/bundler.h"
#include "libbundle/bundling/problem/bundle_problem.h"
#include "libbundle/bundling/problem/bundle_reference.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/io/sequence.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/status.h"
#include "solvers/solver_options.h"
#include "solvers/solver_summary.h"

namespace bundle {

// One solver config of a comparison (configs/solvers/*.yaml; read by
// apps/solver_config.h).
struct SolverConfig {
  std::string name;    // compare.name, or the file stem
  std::string source;  // the path, or "<path> (embedded)"
  SolverOptions solver;
  // compare.cost_tolerance: the largest relative gap to the reference this
  // config is expected to close; >= 0.
  double cost_tolerance = 1e-6;

  // Message names the key: "compare.cost_tolerance = -1; must be >= 0",
  // then SolverOptions::Validate's.
  bool Validate(std::string* error) const;
};

// The linear solver column of a config ("-" for the gradient methods), and
// its loss ("problem" when it keeps the problem's own, else "huber(0.05)").
std::string LinearSolverName(const SolverOptions& options);
std::string LossName(const SolverOptions& options);

// The problem every config starts from, with what is known about its poses.
struct ComparisonProblem {
  std::string source;  // the sequence or file given
  bool from_file = false;
  BundleProblem problem;
  std::vector<Pose3d> initial;     // start of every solve
  std::vector<double> timestamps;  // per pose (a file: the pose index)
  // Ground truth per pose (valid = false where the sequence has none).
  Trajectory ground_truth;
  bool has_ground_truth = false;
  double bundling_s = 0.0;  // the pipeline run (a sequence)
};

// The file starts with a BundleProblem's magic (io/bundle_problem_io.h).
bool IsBundleProblemFile(const std::string& path);

// Runs the bundling pipeline over `reader` and takes its global keyframe
// problem with the initial poses. The bundler's errors; DataError when the
// problem has fewer than two poses.
StatusOr<ComparisonProblem> BuildComparisonProblem(
    const SequenceReader& reader, const BundlingOptions& options,
    const BundlingRunOptions& run, const std::string& source);
// A problem file; its poses are the start. ReadBundleProblem's errors.
StatusOr<ComparisonProblem> ReadComparisonProblem(const std::string& path);

// ATE and RPE (consecutive keyframes) of poses against the ground truth;
// each absent when it cannot be computed.
struct TrajectoryErrors {
  bool ate_ok = false;
  AteResult ate;
  bool rpe_ok = false;
  RpeResult rpe;
};

// A reference solve and the loss it is for.
struct ComparisonReference {
  std::string loss;  // LossName
  ReferenceSummary summary;
};

struct ComparisonRow {
  SolverConfig config;
  SolverSummary summary;
  std::vector<Pose3d> poses;  // the solution
  int reference = -1;  // index into ComparisonResult::references; -1: none
  TrajectoryErrors errors;
};

struct ComparisonResult {
  ComparisonProblem problem;  // its poses at the start
  TrajectoryErrors initial;   // of the start
  bool with_reference = true;
  std::vector<ComparisonReference> references;  // in the configs' order
  std::vector<ComparisonRow> rows;              // one per config, in order

  const ReferenceSummary* ReferenceOf(const ComparisonRow& row) const;
  // (final - reference) / reference; 0 without a reference.
  double RelativeGap(const ComparisonRow& row) const;
  // Why a row's |gap| exceeds its tolerance (empty when it does not or there
  // is no reference): how the solver stopped, PCG steps cut at their
  // iteration limit, a reference that did not converge.
  std::string FlagReason(const ComparisonRow& row) const;
  int NumFlagged() const;

  // The table: config, solver, linear, loss, termination, iterations,
  // linear_its, initial_cost, final_cost, [reference_cost, relative_gap,
  // tolerance,] time_s, [ate_rmse_m, rpe_trans_rmse_m, rpe_rot_rmse_deg,]
  // [flag]; the bracketed groups with references / ground truth.
  std::vector<std::string> TableHeader() const;
  std::vector<std::vector<std::string>> TableCells() const;

  // The poses of a solution with the problem's timestamps.
  Trajectory Stamped(const std::vector<Pose3d>& poses) const;
  Trajectory ValidGroundTruth() const;

  // compare.json: input, input_kind, problem, bundling_s (a sequence),
  // initial, references (with references), results.
  nlohmann::ordered_json ToJson() const;
};

// What the caller is told as the solves end (progress messages).
class ComparisonObserver {
 public:
  virtual ~ComparisonObserver() = default;
  virtual void OnReference(const ComparisonReference& reference) {}
  virtual void OnSolved(const ComparisonRow& row) {}
};

class ComparisonController {
 public:
  // with_reference: a reference solve per distinct loss (the gap column).
  explicit ComparisonController(bool with_reference)
      : with_reference_(with_reference) {}

  // Solves `problem` with every config (validated, unique names) from its
  // start; the result's problem is left at the start.
  ComparisonResult Run(ComparisonProblem problem,
                       const std::vector<SolverConfig>& configs,
                       ComparisonObserver* observer) const;

 private:
  const bool with_reference_;
};

}  // namespace bundle

#endif  // LIBBUNDLE_CONTROLLERS_COMPARISON_CONTROLLER_H_
