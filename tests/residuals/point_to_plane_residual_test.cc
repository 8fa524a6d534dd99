#include "residuals/point_to_plane_residual.h"

#include <gtest/gtest.h>

#include "tests/residuals/dense_residual_checks.h"

namespace bundle {
namespace {

TEST(PointToPlaneResidual, AnalyticMatchesAutoDiffAndNumeric) {
  testing::ExpectAnalyticMatchesAutoDiffAndNumeric<
      PointToPlaneResidual, PointToPlaneResidualAnalytic>();
}

TEST(PointToPlaneResidual, ZeroAtTruthAndInvalidIsZero) {
  testing::ExpectZeroAtTruthAndInvalidIsZero<PointToPlaneResidualAnalytic>();
}

TEST(PointToPlaneResidual, PairPathMatchesPerPixelAndFrozenIsSmooth) {
  testing::ExpectPairMatchesPerPixelAndFrozenIsSmooth<
      PointToPlaneResidualAnalytic, PointToPlanePairAnalytic>();
}

}  // namespace
}  // namespace bundle
