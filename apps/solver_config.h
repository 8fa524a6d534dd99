// Solver config files (configs/solvers/*.yaml) of `bundlekit solve` and
// `bundlekit compare`; what both write about a solve (SolverSummaryJson,
// ConvergenceSeries) is libbundle/controllers/report_json.h's.
//
// A solver config holds
// - solver.<key>: every key of SolverOptions' field list
//   (apps/option_fields.h; `bundlekit config --explain local.solver`
//   lists them);
// - compare.name: label in tables and plots (default: the file stem);
// - compare.cost_tolerance: the largest relative gap
//   (final_cost - reference_cost) / reference_cost to the CHOLMOD reference
//   (compare's reference solve with the same loss) this config is expected
//   to close on a converging problem; the regression suite asserts it;
// and nothing else: an unknown key stops with its name (Config's
// CheckAllConsumed), a bad value with the key and the allowed values.
#ifndef APPS_SOLVER_CONFIG_H_
#define APPS_SOLVER_CONFIG_H_

#include <string>
#include <vector>

#include "libbundle/controllers/comparison_controller.h"
#include "libbundle/controllers/report_json.h"
#include "libbundle/util/status.h"

namespace bundle {

// SolverConfig: libbundle/controllers/comparison_controller.h.

// Reads `path`, a file or, when no such file exists, a config embedded from
// configs/ ("solvers/gn_pcg.yaml", also spelled "configs/solvers/..."), then
// applies `overrides` ("key=value") and validates. InvalidArgument (exit
// code 2) with the source in the message for every problem; NotFound when
// neither a file nor an embedded config has that path.
StatusOr<SolverConfig> LoadSolverConfig(
    const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace bundle

#endif  // APPS_SOLVER_CONFIG_H_
