// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The haptic cue: proportional to ‖û − u‖ above the override threshold, only while ARMED, sent at
// most max_rate_hz but stopped at once, refreshed while it lasts, and nothing when not enabled.
#include <gtest/gtest.h>

#include <cmath>

#include "cbf_teleop/training/rumble_cue.h"

namespace cbf_teleop {
namespace training {
namespace {

constexpr double kThreshold = 0.2;  // m/s², the override threshold

RumbleParams params() {
  RumbleParams p;
  p.enabled = true;
  p.full_scale_mps2 = 4.0;
  p.max_rate_hz = 10.0;
  p.min_change = 0.05;
  p.refresh_s = 0.5;
  return p;
}

TEST(RumbleParams, ValidatesOnlyWhenEnabled) {
  EXPECT_TRUE(params().validate().empty());
  RumbleParams off;
  EXPECT_TRUE(off.validate().empty());
  RumbleParams bad = params();
  bad.full_scale_mps2 = 0.0;
  bad.max_rate_hz = 0.0;
  bad.refresh_s = NAN;
  const std::vector<std::string> e = bad.validate();
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0], "full_scale_mps2: must be in (0, 20]");
  EXPECT_EQ(e[1], "max_rate_hz: must be in (0, 50]");
  EXPECT_EQ(e[2], "refresh_s: must be in (0, 5]");
}

TEST(RumbleCue, ProportionalAboveTheThresholdOnlyWhileArmed) {
  const RumbleCue cue(params(), kThreshold);
  EXPECT_DOUBLE_EQ(cue.target(FlightMode::kArmed, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(cue.target(FlightMode::kArmed, 0.2), 0.0);
  EXPECT_DOUBLE_EQ(cue.target(FlightMode::kArmed, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(cue.target(FlightMode::kArmed, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(cue.target(FlightMode::kArmed, 40.0), 1.0);
  EXPECT_DOUBLE_EQ(cue.target(FlightMode::kArmed, NAN), 0.0);
  for (FlightMode m : {FlightMode::kDisarmed, FlightMode::kFailsafe, FlightMode::kEmergency}) {
    EXPECT_DOUBLE_EQ(cue.target(m, 2.0), 0.0) << toString(m);
  }
  RumbleParams off = params();
  off.enabled = false;
  EXPECT_DOUBLE_EQ(RumbleCue(off, kThreshold).target(FlightMode::kArmed, 2.0), 0.0);
}

// GIVEN an override that grows every 10 ms step for 1 s at 100 Hz THEN at most max_rate_hz
// messages a second go out, and each carries the intensity of its step.
TEST(RumbleCue, RateLimited) {
  RumbleCue cue(params(), kThreshold);
  EXPECT_TRUE(cue.update(0.0, FlightMode::kDisarmed, 0.0).send);  // the first: a zero
  int sent = 0;
  double last_t = -1.0;
  for (int k = 1; k <= 100; ++k) {
    const double t = 0.01 * k;
    const double deviation = 0.3 + 0.03 * k;
    const RumbleCommand c = cue.update(t, FlightMode::kArmed, deviation);
    if (!c.send) continue;
    ++sent;
    EXPECT_DOUBLE_EQ(c.intensity, std::min(1.0, deviation / 4.0));
    if (last_t >= 0.0) {
      EXPECT_GE(t - last_t, 0.1 - 1e-9);
    }
    last_t = t;
  }
  EXPECT_GE(sent, 9);
  EXPECT_LE(sent, 11);
}

TEST(RumbleCue, StopsAtOnceWhenDisarmedOrNoLongerOverriding) {
  RumbleCue cue(params(), kThreshold);
  cue.update(0.0, FlightMode::kArmed, 0.0);
  ASSERT_TRUE(cue.update(0.2, FlightMode::kArmed, 2.0).send);
  // 10 ms later: within the rate limit, but a stop goes out at once.
  const RumbleCommand stop = cue.update(0.21, FlightMode::kDisarmed, 2.0);
  EXPECT_TRUE(stop.send);
  EXPECT_DOUBLE_EQ(stop.intensity, 0.0);
  EXPECT_FALSE(cue.update(0.22, FlightMode::kDisarmed, 0.0).send);  // zero is not repeated
  // A new rise waits for the rate limit.
  EXPECT_FALSE(cue.update(0.23, FlightMode::kArmed, 2.0).send);
  EXPECT_TRUE(cue.update(0.31, FlightMode::kArmed, 2.0).send);
  const RumbleCommand below = cue.update(0.32, FlightMode::kArmed, 0.1);
  EXPECT_TRUE(below.send);
  EXPECT_DOUBLE_EQ(below.intensity, 0.0);
}

TEST(RumbleCue, SmallChangesWaitForTheRefresh) {
  RumbleCue cue(params(), kThreshold);
  cue.update(0.0, FlightMode::kArmed, 2.0);
  EXPECT_DOUBLE_EQ(cue.sent(), 0.5);
  EXPECT_FALSE(cue.update(0.2, FlightMode::kArmed, 2.1).send);  // 0.025 < min_change
  EXPECT_FALSE(cue.update(0.4, FlightMode::kArmed, 2.1).send);
  const RumbleCommand refresh = cue.update(0.5, FlightMode::kArmed, 2.1);
  EXPECT_TRUE(refresh.send);
  EXPECT_DOUBLE_EQ(refresh.intensity, 0.525);
}

TEST(RumbleCue, NeverSendsAnythingButZeroWhenNotEnabled) {
  RumbleParams p = params();
  p.enabled = false;
  RumbleCue cue(p, kThreshold);
  EXPECT_TRUE(cue.update(0.0, FlightMode::kArmed, 3.0).send);
  for (int k = 1; k < 100; ++k) {
    const RumbleCommand c = cue.update(0.01 * k, FlightMode::kArmed, 3.0);
    EXPECT_FALSE(c.send);
    EXPECT_DOUBLE_EQ(c.intensity, 0.0);
  }
}

}  // namespace
}  // namespace training
}  // namespace cbf_teleop
