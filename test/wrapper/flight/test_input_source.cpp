// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// InputSource: one publisher per input. Two gamepads on `joy` or two mocap bridges on `pose`
// refuse arming by name, and a second one appearing in flight is ignored, never flown.
#include "cbf_teleop/wrapper/flight/input_source.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace cbf_teleop {
namespace wrapper {
namespace {

using Names = std::vector<std::string>;
using Verdict = InputSource::Verdict;

TEST(InputSource, CountsThePublishersHeardWithinTheWindow) {
  InputSource pose(1.0);
  EXPECT_EQ(pose.count(0.0), 0);
  EXPECT_EQ(pose.accept("/vrpn_a", 0.0), Verdict::kUse);
  EXPECT_EQ(pose.accept("/vrpn_a", 0.01), Verdict::kUse);
  EXPECT_EQ(pose.count(0.01), 1);
  EXPECT_EQ(pose.accept("/vrpn_b", 0.5), Verdict::kUse);  // unbound: every message is used
  EXPECT_EQ(pose.count(0.5), 2);
  EXPECT_EQ(pose.present(0.5), (Names{"/vrpn_a", "/vrpn_b"}));
  EXPECT_EQ(joinNames(pose.present(0.5)), "/vrpn_a and /vrpn_b");
  // /vrpn_a stops: gone a window after its last message.
  EXPECT_EQ(pose.count(1.0), 2);
  EXPECT_EQ(pose.count(1.02), 1);
  EXPECT_EQ(pose.present(1.02), (Names{"/vrpn_b"}));
  EXPECT_TRUE(pose.intruders(1.02).empty());  // nothing is an intruder while unbound
}

TEST(InputSource, BoundToTheArmedPublisherItIgnoresANewcomerAndReportsItOnce) {
  InputSource joy(1.0);
  for (int k = 0; k < 10; ++k) joy.accept("/crazyflie/joy", 0.02 * k);
  joy.bind();  // armed
  EXPECT_EQ(joy.boundTo(), "/crazyflie/joy");
  EXPECT_EQ(joy.accept("/station2/joy", 0.3), Verdict::kIgnoreNewcomer);
  EXPECT_EQ(joy.accept("/station2/joy", 0.32), Verdict::kIgnore);
  EXPECT_EQ(joy.accept("/crazyflie/joy", 0.33), Verdict::kUse);
  EXPECT_EQ(joy.intruders(0.33), (Names{"/station2/joy"}));
  EXPECT_EQ(joy.ignored(), 2);
  // The bound pad goes silent: nobody else takes its place (its loss is the failsafe's).
  EXPECT_EQ(joy.accept("/station2/joy", 1.2), Verdict::kIgnore);
  EXPECT_EQ(joy.accept("/station2/joy", 1.9), Verdict::kIgnore);
  EXPECT_EQ(joy.boundTo(), "/crazyflie/joy");
  EXPECT_TRUE(joy.bound());
  // The newcomer leaves and comes back: a newcomer again, reported again.
  EXPECT_TRUE(joy.intruders(3.5).empty());
  EXPECT_EQ(joy.accept("/station2/joy", 3.5), Verdict::kIgnoreNewcomer);
  // Disarmed: unbound, both count, so arming is refused until one leaves.
  joy.accept("/crazyflie/joy", 3.6);
  joy.unbind();
  EXPECT_FALSE(joy.bound());
  EXPECT_EQ(joy.boundTo(), "");
  EXPECT_EQ(joy.accept("/station2/joy", 3.7), Verdict::kUse);
  EXPECT_EQ(joy.count(3.7), 2);
}

TEST(InputSource, BindsToTheLatestPublisherAndNothingWithoutOne) {
  InputSource pose(1.0);
  pose.bind();
  EXPECT_FALSE(pose.bound());
  EXPECT_EQ(pose.accept("/a", 0.0), Verdict::kUse);
  pose.accept("/b", 2.0);
  pose.bind();
  EXPECT_EQ(pose.boundTo(), "/b");
  EXPECT_EQ(pose.accept("/a", 2.1), Verdict::kIgnoreNewcomer);
}

TEST(InputSource, ForgetsAbsentPublishersButNeverTheBoundOne) {
  InputSource pose(1.0);
  pose.accept("/bridge", 0.0);
  pose.bind();
  // Many short-lived publishers come and go (rostopic pub in a loop): memory stays bounded and
  // the bound one stays bound.
  for (int k = 0; k < 1000; ++k) {
    const double t = 2.0 * (k + 1);
    EXPECT_EQ(pose.accept("/probe_" + std::to_string(k), t), Verdict::kIgnoreNewcomer);
    EXPECT_EQ(pose.accept("/bridge", t + 0.01), Verdict::kUse);
  }
  EXPECT_EQ(pose.boundTo(), "/bridge");
  EXPECT_EQ(pose.count(2000.5), 2);
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
