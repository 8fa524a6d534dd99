#include "libbundle/util/string_util.h"

#include <cmath>

#include <gtest/gtest.h>

namespace bundle {
namespace {

TEST(StringUtil, SplitAndTrim) {
  EXPECT_EQ(Trim("  a b \t\n"), "a b");
  EXPECT_EQ(SplitWhitespace(" 1.0  2\t3 "),
            (std::vector<std::string>{"1.0", "2", "3"}));
  EXPECT_EQ(Split("a,,b", ','), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_TRUE(StartsWith("# comment", "#"));
  EXPECT_TRUE(EndsWith("depth.png", ".png"));
  EXPECT_FALSE(EndsWith("a", "png"));
  EXPECT_EQ(ToLower("TUM"), "tum");
}

TEST(StringUtil, ParseIsStrict) {
  double d = 0.0;
  EXPECT_TRUE(ParseDouble(" 1305031102.175 ", &d));
  EXPECT_DOUBLE_EQ(d, 1305031102.175);
  EXPECT_FALSE(ParseDouble("1.5xyz", &d));
  EXPECT_FALSE(ParseDouble("", &d));
  EXPECT_FALSE(ParseDouble("1e999", &d));
  EXPECT_TRUE(ParseDouble("nan", &d));
  EXPECT_TRUE(std::isnan(d));
  long long i = 0;
  EXPECT_TRUE(ParseInt("-42", &i));
  EXPECT_EQ(i, -42);
  EXPECT_FALSE(ParseInt("4.2", &i));
}

TEST(StringUtil, FormatDoubleRoundTrips) {
  const double x = 0.1 + 0.2;
  double back = 0.0;
  ASSERT_TRUE(ParseDouble(FormatDouble(x), &back));
  EXPECT_EQ(back, x);
}

// Messages quote values as the user wrote them (issue 19): the shortest
// form that reads back, integers without an exponent.
TEST(StringUtil, FormatDoubleIsShortest) {
  EXPECT_EQ(FormatDouble(0.05), "0.05");
  EXPECT_EQ(FormatDouble(0.0005), "0.0005");
  EXPECT_EQ(FormatDouble(1e-7), "1e-07");
  EXPECT_EQ(FormatDouble(20.0), "20");
  EXPECT_EQ(FormatDouble(20.0, 6), "20");
  EXPECT_EQ(FormatDouble(123456789.0), "123456789");
  EXPECT_EQ(FormatDouble(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(FormatDouble(1.0 / 3.0, 4), "0.3333");
  EXPECT_EQ(FormatDouble(-2.5), "-2.5");
}

}  // namespace
}  // namespace bundle
