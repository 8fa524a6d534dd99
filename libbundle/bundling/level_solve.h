// The solve of one level of the hierarchy (chunk-local, global over the
// keyframes), shared by the chunk and global stages: Gauss-Newton steps
// under a weight schedule, and BundleFusion's remove-the-worst-pair rounds
// (Dai et al., TOG 2017, sec. 4.3).
#ifndef LIBBUNDLE_BUNDLING_LEVEL_SOLVE_H_
#define LIBBUNDLE_BUNDLING_LEVEL_SOLVE_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "libbundle/bundling/bundling_options.h"
#include "libbundle/bundling/problem/bundle_problem.h"
#include "solvers/solver_summary.h"

namespace bundle {

// A pair of poses of a problem (frame_i, frame_j), as the correspondences
// name them.
using PairKey = std::pair<int, int>;

// Solves *problem with one GN step per schedule entry (weights of step k
// from level's schedules), or in one call when there is no schedule.
// dense = false drops the dense terms. Appends one summary per solve to
// *solves; stops after the first solve whose solution is not usable
// (SolverSummary::IsSolutionUsable) and returns false then.
bool SolveLevel(const LevelOptions& level, bool dense, int num_threads,
                BundleProblem* problem, std::vector<SolverSummary>* solves);

// SolveLevel, then repeatedly drops the pair with the largest max residual
// above level.max_residual and solves again (at most
// level.max_outlier_rounds times). Returns the removed pairs in removal
// order; *max_residual is the final worst pair's. A solve without a usable
// solution ends it with *usable = false: residuals at poses the solver did
// not produce are no evidence against a pair.
std::vector<PairKey> SolveWithOutlierRemoval(const LevelOptions& level,
                                             bool dense, int num_threads,
                                             BundleProblem* problem,
                                             std::vector<SolverSummary>* solves,
                                             double* max_residual,
                                             bool* usable);

// Largest |world_from_cam_i * p_i - world_from_cam_j * p_j| over the sparse
// correspondences of each (frame_i, frame_j) pair, metres.
std::map<PairKey, double> MaxPairResiduals(const BundleProblem& problem);

// The largest of MaxPairResiduals (0 without correspondences).
double MaxResidual(const BundleProblem& problem);

// Poses reachable from pose `root` through pairs with sparse
// correspondences.
std::vector<bool> ConnectedPoses(const BundleProblem& problem, int root = 0);

// Why the last of `solves` gave no usable solution, e.g. "solve 2
// (gauss_newton/pcg) FAILURE: initial cost or gradient is not finite"
// (solves counted from 1 over the level).
std::string LastSolveFailure(const std::vector<SolverSummary>& solves);

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_LEVEL_SOLVE_H_
