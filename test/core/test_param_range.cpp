// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The shared range rule of the validate()s: which values a range holds (both kinds of end,
// unbounded ends, never NaN or infinity) and the message it gives, the numbers as they read.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/param_range.h"

namespace cbf_teleop {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(ParamRange, EndsAreClosedOrOpenAsNamed) {
  EXPECT_TRUE(closedRange(0.0, 1.0).contains(0.0));
  EXPECT_TRUE(closedRange(0.0, 1.0).contains(1.0));
  EXPECT_FALSE(openClosedRange(0.0, 1.0).contains(0.0));
  EXPECT_TRUE(openClosedRange(0.0, 1.0).contains(1.0));
  EXPECT_TRUE(closedOpenRange(0.0, 1.0).contains(0.0));
  EXPECT_FALSE(closedOpenRange(0.0, 1.0).contains(1.0));
  EXPECT_FALSE(openRange(0.0, 1.0).contains(0.0));
  EXPECT_FALSE(openRange(0.0, 1.0).contains(1.0));
  EXPECT_TRUE(openRange(0.0, 1.0).contains(0.5));
  EXPECT_FALSE(closedRange(0.0, 1.0).contains(std::nextafter(1.0, 2.0)));
  EXPECT_FALSE(closedRange(0.0, 1.0).contains(-1e-300));
}

TEST(ParamRange, NoRangeHoldsNanOrInfinity) {
  for (const ParamRange& r :
       {closedRange(-1.0, 1.0), atLeast(0.0), above(0.0), atMost(5.0), below(5.0), ParamRange()}) {
    SCOPED_TRACE(r.rule());
    EXPECT_FALSE(r.contains(std::nan("")));
    EXPECT_FALSE(r.contains(kInf));
    EXPECT_FALSE(r.contains(-kInf));
  }
  EXPECT_TRUE(atLeast(0.0).contains(1e300));
  EXPECT_FALSE(above(0.0).contains(0.0));
  EXPECT_TRUE(atMost(5.0).contains(-1e300));
  EXPECT_FALSE(below(5.0).contains(5.0));
}

TEST(ParamRange, RulesSayTheRangeAsItReads) {
  EXPECT_EQ(closedRange(10.0, 1000.0).rule(), "must be in [10, 1000]");
  EXPECT_EQ(openClosedRange(0.0, 5.0).rule(), "must be in (0, 5]");
  EXPECT_EQ(closedOpenRange(-1.0, 1.0).rule(), "must be in [-1, 1)");
  EXPECT_EQ(openRange(0.0, 9.81).rule(), "must be in (0, 9.81)");
  EXPECT_EQ(closedRange(1000.0, 1e6).rule(), "must be in [1000, 1e6]");
  EXPECT_EQ(closedRange(2.5e-5, 0.15).rule(), "must be in [2.5e-5, 0.15]");
  EXPECT_EQ(atLeast(0.0).rule(), "must be at least 0");
  EXPECT_EQ(above(0.0).rule(), "must be above 0");
  EXPECT_EQ(atMost(60000.0).rule(), "must be at most 60000");
  EXPECT_EQ(below(1.0).rule(), "must be below 1");
  EXPECT_EQ(ParamRange().rule(), "must be a finite number");
  EXPECT_EQ(openClosedRange(0.0, 60.0 * kDegToRad).shownIn(kRadToDeg, "deg").rule(),
            "must be in (0, 60 deg]");
  EXPECT_EQ(closedRange(-5.0 * kDegToRad, 5.0 * kDegToRad).shownIn(kRadToDeg, "deg").rule(),
            "must be in [-5 deg, 5 deg]");
}

TEST(ParamRange, CheckRangeAppendsKeyRuleAndWhyOnlyWhenOutside) {
  std::vector<std::string> errors;
  EXPECT_TRUE(checkRange("rate_hz", 100.0, closedRange(10.0, 1000.0), &errors));
  EXPECT_TRUE(errors.empty());
  EXPECT_FALSE(checkRange("rate_hz", 5.0, closedRange(10.0, 1000.0), &errors,
                          "the firmware levels out after 0.5 s without commands"));
  EXPECT_FALSE(checkRange("shutdown_zero_s", std::nan(""), closedRange(0.1, 5.0), &errors));
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors[0],
            "rate_hz: must be in [10, 1000] (the firmware levels out after 0.5 s without "
            "commands)");
  EXPECT_EQ(errors[1], "shutdown_zero_s: must be in [0.1, 5]");
}

TEST(ParamRange, BoundsAreShortAndReadBack) {
  EXPECT_EQ(formatBound(0.0), "0");
  EXPECT_EQ(formatBound(-10.0), "-10");
  EXPECT_EQ(formatBound(0.04), "0.04");
  EXPECT_EQ(formatBound(1e6), "1e6");
  EXPECT_EQ(formatBound(1e300), "1e300");
  EXPECT_EQ(formatBound(1e-12), "1e-12");
  EXPECT_EQ(formatBound(123456.0), "123456");
  EXPECT_EQ(std::stod(formatBound(9.81)), 9.81);
}

}  // namespace
}  // namespace cbf_teleop
