#include "residuals/photometric_residual.h"

#include <gtest/gtest.h>

#include "tests/residuals/dense_residual_checks.h"

namespace bundle {
namespace {

TEST(PhotometricResidual, AnalyticMatchesAutoDiffAndNumeric) {
  testing::ExpectAnalyticMatchesAutoDiffAndNumeric<
      PhotometricResidual, PhotometricResidualAnalytic>();
}

TEST(PhotometricResidual, ZeroAtTruthAndInvalidIsZero) {
  testing::ExpectZeroAtTruthAndInvalidIsZero<PhotometricResidualAnalytic>();
}

TEST(PhotometricResidual, PairPathMatchesPerPixelAndFrozenIsSmooth) {
  testing::ExpectPairMatchesPerPixelAndFrozenIsSmooth<
      PhotometricResidualAnalytic, PhotometricPairAnalytic>();
}

}  // namespace
}  // namespace bundle
