#include "tests/regression/bounds.h"

#include <gtest/gtest.h>

#include "libbundle/io/config.h"

#ifndef BUNDLE_SOURCE_DIR
#error "BUNDLE_SOURCE_DIR must point at the repository"
#endif

namespace bundle {
namespace testing {

double Bound(const std::string& key) {
  StatusOr<Config> config = Config::FromFile(std::string(BUNDLE_SOURCE_DIR) +
                                             "/tests/regression/bounds.yaml");
  EXPECT_TRUE(config.ok()) << config.status().message();
  double value = -1.0;
  if (config.ok()) {
    const Status s = config->Get(key, &value);
    EXPECT_TRUE(s.ok()) << s.message();
  }
  EXPECT_GE(value, 0.0) << "bounds.yaml has no " << key;
  return value;
}

}  // namespace testing
}  // namespace bundle
