#include "libbundle/bundling/problem/bundle_reference.h"

#include <cmath>
#include <optional>

#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"
#include "solvers/nlls_evaluator.h"
#include "solvers/solver.h"

namespace bundle {

SolverOptions ReferenceSolverOptions(const SolverOptions& loss_from) {
  SolverOptions reference;
  // Levenberg-Marquardt: its steps never raise the cost, where Gauss-Newton
  // on the piecewise live energy can cycle between associations.
  reference.type = SolverType::kLevenbergMarquardt;
  reference.linear = LinearSolverType::kCholmod;
  reference.max_iterations = 200;
  reference.function_tolerance = 1e-14;
  reference.gradient_tolerance = 1e-14;
  reference.parameter_tolerance = 1e-12;
  reference.override_loss = loss_from.override_loss;
  reference.loss = loss_from.loss;
  reference.num_threads = loss_from.num_threads;
  return reference;
}

namespace {

// Cost and max |gradient| of the live energy at the current poses.
bool LiveCost(const BundleProblem& problem, const SolverOptions& solver,
              double* cost, double* gradient_max_norm) {
  const NllsProblem live = problem.BuildNllsProblem();
  const NllsEvaluator evaluator(&live, solver.num_threads,
                                solver.override_loss
                                    ? std::optional<RobustLoss>(solver.loss)
                                    : std::nullopt);
  Eigen::VectorXd gradient;
  const bool finite =
      evaluator.Linearize(cost, &gradient, nullptr, false, nullptr);
  *gradient_max_norm =
      gradient.size() > 0 ? gradient.lpNorm<Eigen::Infinity>() : 0.0;
  return finite;
}

double FinalGradient(const SolverSummary& summary) {
  return summary.per_iteration.empty()
             ? 0.0
             : summary.per_iteration.back().gradient_max_norm;
}

}  // namespace

ReferenceSummary SolveReference(const BundleReferenceOptions& options,
                                BundleProblem* problem) {
  const Timer timer;
  ReferenceSummary out;
  {
    NllsProblem live = problem->BuildNllsProblem();
    out.live = Solve(options.solver, &live);
  }
  const bool dense = !problem->dense_pairs().empty();
  const bool finite =
      LiveCost(*problem, options.solver, &out.cost, &out.gradient_max_norm);
  // The kept point (lowest live cost so far) and what is known of it.
  std::vector<Pose3d> best = problem->Poses();
  bool best_fixed_point = !dense;
  out.smooth_gradient_max_norm = FinalGradient(out.live);
  int best_round = -1;
  bool last_converged = out.live.termination == TerminationType::kConvergence;
  if (dense && out.live.IsSolutionUsable() && finite) {
    BundleProblem::DenseAssociations association = problem->AssociateDense();
    for (const auto& rows : association) {
      out.num_dense_rows += static_cast<int64_t>(rows.size());
    }
    for (int round = 0; round < options.max_frozen_rounds; ++round) {
      NllsProblem frozen = problem->BuildNllsProblem(&association);
      out.frozen.push_back(Solve(options.solver, &frozen));
      const SolverSummary& solved = out.frozen.back();
      last_converged = solved.termination == TerminationType::kConvergence;
      if (!solved.IsSolutionUsable()) break;
      BundleProblem::DenseAssociations next = problem->AssociateDense();
      const int64_t changes = CountAssociationChanges(association, next);
      out.association_changes.push_back(changes);
      double cost = 0.0;
      double gradient = 0.0;
      if (!LiveCost(*problem, options.solver, &cost, &gradient)) break;
      // What the rows that switch at this frozen optimum do to the cost.
      out.frozen_optimum_cost = solved.final_cost;
      out.last_frozen_changes = changes;
      out.association_resolution = std::abs(cost - solved.final_cost) / cost;
      if (!(cost <= out.cost)) break;  // the switches raise the live cost
      best = problem->Poses();
      best_round = round;
      out.cost = cost;
      out.gradient_max_norm = gradient;
      out.smooth_gradient_max_norm = FinalGradient(solved);
      best_fixed_point = changes == 0;
      if (best_fixed_point) break;
      association = std::move(next);
    }
    for (int i = 0; i < problem->NumPoses(); ++i) {
      problem->SetPose(i, best[i]);
    }
  }
  out.fixed_point = best_fixed_point;
  out.converged = finite && last_converged && (!dense || !out.frozen.empty());
  std::string changes;
  for (size_t k = 0; k < out.association_changes.size(); ++k) {
    changes += (k ? ", " : "") + std::to_string(out.association_changes[k]);
  }
  out.message = "live " + std::to_string(out.live.iterations) + " its (" +
                TerminationTypeName(out.live.termination) + ")";
  if (!out.frozen.empty()) {
    out.message +=
        ", " + std::to_string(out.frozen.size()) +
        " frozen round(s), association changes " + changes + " of " +
        std::to_string(out.num_dense_rows) + " rows; kept " +
        (best_round < 0 ? std::string("the live solve")
                        : "round " + std::to_string(best_round + 1)) +
        (best_fixed_point
             ? std::string(" (fixed point)")
             : "; at the last frozen optimum " +
                   std::to_string(out.last_frozen_changes) +
                   " rows switch, changing the cost by " +
                   FormatDouble(out.association_resolution, 3) +
                   " (relative): the resolution of this piecewise energy");
  }
  out.message +=
      std::string(out.converged ? "; converged" : "; NOT converged") +
      ", cost " + FormatDouble(out.cost, 12) + ", max |g| smooth piece " +
      FormatDouble(out.smooth_gradient_max_norm, 3) + ", live " +
      FormatDouble(out.gradient_max_norm, 3);
  out.total_time_s = timer.ElapsedSeconds();
  return out;
}

}  // namespace bundle
