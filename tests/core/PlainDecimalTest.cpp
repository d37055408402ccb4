#include "hexflesh/util/PlainDecimal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace hexflesh {
namespace {

TEST(PlainDecimal, WritesShortValuesAsTheyAre) {
  EXPECT_EQ(plainDecimal(0.5), "0.5");
  EXPECT_EQ(plainDecimal(-55.25), "-55.25");
  EXPECT_EQ(plainDecimal(0), "0");
}

TEST(PlainDecimal, WritesOutWhatWouldTakeAnExponent) {
  EXPECT_EQ(plainDecimal(1e-5), "0.00001");
  EXPECT_EQ(plainDecimal(-2.5e-7), "-0.00000025");
  EXPECT_EQ(plainDecimal(2.5e20), "250000000000000000000");
}

// Every magnitude from 1e-30 to 1e30, with digits that fill a double: no exponent, and the same double back.
TEST(PlainDecimal, GivesBackTheSameDouble) {
  for (int exponent = -30; exponent <= 30; ++exponent)
    for (const double mantissa : {1.0, -1.0 / 3.0, 2.0 / 7.0, 9.999999999999998}) {
      const double value = mantissa * std::pow(10.0, exponent);
      const std::string text = plainDecimal(value);
      EXPECT_EQ(text.find_first_of("eE"), std::string::npos) << text;
      EXPECT_EQ(std::stod(text), value) << text;
    }
}

}  // namespace
}  // namespace hexflesh
