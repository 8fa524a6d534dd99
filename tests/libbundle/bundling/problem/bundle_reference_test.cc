#include "libbundle/bundling/problem/bundle_reference.h"

#include <iostream>

#include <gtest/gtest.h>

#include "solvers/nlls_evaluator.h"
#include "solvers/solver.h"
#include "tests/testing/synthetic_bundle.h"

namespace bundle {
namespace {

// On a sparse + dense problem the reference ends at a fixed point of the
// dense association with a vanishing live gradient, at a cost no higher
// than Gauss-Newton + CHOLMOD on the live energy alone; without dense pairs
// it is the live solve.
TEST(BundleReference, ConvergesToAFixedPointOfTheAssociation) {
  testing::SyntheticBundleOptions synth;
  synth.num_poses = 10;
  synth.points_per_pair = 10;
  synth.noise = 0.002;
  synth.dense = true;
  synth.init_rotation_noise = 0.01;
  synth.init_translation_noise = 0.01;
  synth.seed = 9;
  testing::SyntheticBundle bundle = testing::MakeSyntheticBundle(synth);
  bundle.problem.terms().dense_pixel_stride = 2;
  BundleReferenceOptions options;
  options.solver = ReferenceSolverOptions(SolverOptions());
  const ReferenceSummary reference = SolveReference(options, &bundle.problem);
  std::cout << reference.message << "\n";
  EXPECT_TRUE(reference.converged) << reference.message;
  EXPECT_TRUE(reference.fixed_point) << reference.message;
  EXPECT_EQ(reference.association_resolution, 0.0);
  ASSERT_FALSE(reference.association_changes.empty());
  EXPECT_EQ(reference.association_changes.back(), 0);
  EXPECT_GT(reference.num_dense_rows, 1000);
  EXPECT_EQ(reference.association_changes.size(), reference.frozen.size());
  // The live energy at the reference point: the reported cost, and flat.
  NllsProblem live = bundle.problem.BuildNllsProblem();
  const NllsEvaluator evaluator(&live, 1);
  double cost = 0.0;
  ASSERT_TRUE(evaluator.Cost(&cost));
  EXPECT_EQ(cost, reference.cost);
  ASSERT_FALSE(reference.live.per_iteration.empty());
  EXPECT_LT(reference.gradient_max_norm,
            1e-6 * reference.live.per_iteration[0].gradient_max_norm);
  EXPECT_LE(reference.cost, reference.live.final_cost * (1 + 1e-12));

  // Sparse only: one live solve, converged.
  testing::SyntheticBundleOptions sparse_synth = synth;
  sparse_synth.dense = false;
  testing::SyntheticBundle sparse = testing::MakeSyntheticBundle(sparse_synth);
  const ReferenceSummary sparse_reference =
      SolveReference(options, &sparse.problem);
  EXPECT_TRUE(sparse_reference.converged) << sparse_reference.message;
  EXPECT_TRUE(sparse_reference.frozen.empty());
  EXPECT_EQ(sparse_reference.cost, sparse_reference.live.final_cost);
}

}  // namespace
}  // namespace bundle
