// The bounds of the regression tests (tests/regression/bounds.yaml).
#ifndef TESTS_REGRESSION_BOUNDS_H_
#define TESTS_REGRESSION_BOUNDS_H_

#include <string>

namespace bundle {
namespace testing {

// bounds.yaml's value of `key` (e.g. "synthetic_loop.ate_rmse_m"); a test
// failure and -1 when the file or the key is missing.
double Bound(const std::string& key);

}  // namespace testing
}  // namespace bundle

#endif  // TESTS_REGRESSION_BOUNDS_H_
