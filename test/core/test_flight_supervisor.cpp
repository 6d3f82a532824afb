// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/flight_supervisor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/joystick_map.h"
#include "cbf_teleop/core/landing.h"
#include "cbf_teleop/core/thrust_map.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = 0.01;  // 100 Hz timer
constexpr double kMass_kg = 0.033;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// config/rectifier.yaml's supervisor with the timings the tests below are written against.
SupervisorParams supervisorParams() {
  SupervisorParams p = test::supervisorParams();
  // A pose or the rectifier is lost after 0.1 s.
  p.pose_timeout_s = 0.1;
  p.rectifier_failure_timeout_s = 0.1;
  // The open-loop descent: 85 % of the hover thrust for 3 s.
  p.descent_thrust_fraction = 0.85;
  p.descent_duration_s = 3.0;
  // Landed below 0.1 m; the coasting landing stops 1 s later, the joystick-lost one after 8 s.
  p.landed_height_m = 0.1;
  p.touchdown_wait_s = 1.0;
  p.descent_timeout_s = 8.0;
  // The yaw hold's gains and the arming slew.
  p.yaw_hold.kp_per_s = 2.0;
  p.yaw_hold.ki_per_s2 = 0.2;
  p.yaw_hold.kd = 0.05;
  p.yaw_hold.max_integral_radps = 20.0 * kDeg;
  p.arm_thrust_slew_pwm_per_s = 60000.0;
  return p;
}

/// `d` is in `mode` with the motors off.
void expectMotorsOff(const SupervisorDecision& d, FlightMode mode) {
  EXPECT_EQ(d.mode, mode);
  EXPECT_EQ(d.command.thrust_pwm, 0.0);
}

/// `event` is the one event `d` reports.
void expectOnlyEvent(const SupervisorDecision& d, SupervisorEvent event) {
  ASSERT_EQ(d.num_events, 1);
  EXPECT_EQ(d.events[0].event, event);
}

enum class FakeRectifier { kPassThrough, kRelaxed, kInvalidQp, kNonFinite, kNotRun };

// Drives a supervisor at 100 Hz the way rectifier_node will: a gamepad (through the real
// Xbox mapping), a pose source and a fake rectifier.
class Harness {
 public:
  explicit Harness(bool checks_ok = true)
      : mapping_(xbox360Mapping()),
        supervisor_(supervisorParams(), crazyflie2ThrustMap(), kMass_kg, checks_ok) {
    state.position_m = Eigen::Vector3d(0.0, 0.0, 0.8);
  }

  // Stick/button state of the pad; sent each tick while joystick_connected.
  CrazyflieCommand sticks{0.0, 0.0, 0.0, 0.0};
  bool arm = false, disarm = false, emergency = false;
  bool joystick_connected = true;
  bool joystick_corrupt = false;  // NaN in the thrust axis
  double joystick_delay_s = 0.0;  // receive time = t - delay

  // Raw thrust axis (axes[1] of the Xbox mapping) sent instead of the encoded sticks when set:
  // what `joy` reports for an axis that has not moved since it opened the pad is exactly 0.0.
  bool raw_thrust_axis = false;
  float thrust_axis = 0.0f;
  LinkObservation link;  // not checked unless a test sets it
  InputSources sources;  // one publisher each, a running clock, unchanged parameters

  bool estimator_initialized = true;
  double pose_age_s = 0.005;
  PoseCheck last_check = PoseCheck::kAccepted;
  VehicleState state;
  Eigen::Vector3d disturbance = Eigen::Vector3d::Zero();

  FakeRectifier rectifier = FakeRectifier::kPassThrough;
  int rectifier_calls = 0;
  int rectifier_resets = 0;
  CrazyflieCommand last_rectifier_input;

  double t = 0.0;

  const SupervisorDecision& tick() {
    JoystickReading reading;
    const JoystickReading* joy = nullptr;
    if (joystick_connected) {
      std::array<float, 8> axes;
      std::array<std::int32_t, 11> buttons;
      EXPECT_TRUE(encodeJoystick(mapping_, sticks, arm, disarm, emergency, axes.data(), 8,
                                 buttons.data(), 11));
      if (joystick_corrupt) axes[1] = std::numeric_limits<float>::quiet_NaN();
      if (raw_thrust_axis) axes[1] = thrust_axis;
      reading = mapJoystick(mapping_, axes.data(), 8, buttons.data(), 11);
      joy = &reading;
    }
    SupervisorInputs in;
    in.joystick = joy;
    in.joystick_receive_s = t - joystick_delay_s;
    in.estimator_initialized = estimator_initialized;
    in.pose_age_s = pose_age_s;
    in.last_pose_check = last_check;
    in.state = state;
    in.link = link;
    in.disturbance_mps2 = disturbance;
    in.sources = sources;

    const SupervisorDecision& pre = supervisor_.preStep(t, in);
    if (pre.just_armed) ++rectifier_resets;
    RectifierResult result;
    const RectifierResult* result_ptr = nullptr;
    if (pre.rectify && rectifier != FakeRectifier::kNotRun) {
      ++rectifier_calls;
      last_rectifier_input = pre.command;
      result.command = pre.command;
      result.input_valid = true;
      result.qp.status = QpStatus::kOptimal;
      if (rectifier == FakeRectifier::kRelaxed) {
        result.qp.status = QpStatus::kRelaxed;
        result.command.roll_rad = 0.1;  // the "minimum-violation" command
      } else if (rectifier == FakeRectifier::kInvalidQp) {
        result.qp.status = QpStatus::kIterationLimit;
      } else if (rectifier == FakeRectifier::kNonFinite) {
        result.command.pitch_rad = kNaN;
      }
      result_ptr = &result;
    }
    const SupervisorDecision& out = supervisor_.postStep(result_ptr);
    checkSane(out);
    for (int i = 0; i < out.num_events; ++i) events.push_back(out.events[i].event);
    t += kDt;
    return out;
  }

  // Ticks n times; returns the last decision (a copy).
  SupervisorDecision run(int n) {
    SupervisorDecision d;
    for (int i = 0; i < n; ++i) d = tick();
    return d;
  }

  // Arms from the disarmed state: baseline message, then an arm press, then release.
  void armNow() {
    const CrazyflieCommand saved = sticks;
    sticks.thrust_pwm = 0.0;
    run(2);
    arm = true;
    const SupervisorDecision d = tick();
    ASSERT_EQ(d.mode, FlightMode::kArmed) << toString(d.arm_refusal);
    ASSERT_TRUE(d.just_armed);
    arm = false;
    sticks = saved;
  }

  // One tick with the arm button pressed, released after it.
  SupervisorDecision pressArm() {
    arm = true;
    const SupervisorDecision d = tick();
    arm = false;
    return d;
  }

  // Arms and flies `ticks` ticks with the thrust stick at `thrust_pwm` (above hover).
  void flyArmed(int ticks, double thrust_pwm = 42000.0) {
    armNow();
    sticks.thrust_pwm = thrust_pwm;
    run(ticks);
  }

  // Arms, then climbs through the hover thrust, which ends the post-arm thrust slew.
  void armAndRamp() {
    armNow();
    const CrazyflieCommand saved = sticks;
    sticks.thrust_pwm = 60000.0;
    for (int i = 0; i < 200 && tick().thrust_slew_limited; ++i) {
    }
    sticks = saved;
  }

  // Back pressed and released.
  void disarmNow() {
    arm = false;
    disarm = true;
    tick();
    disarm = false;
    tick();
  }

  bool saw(SupervisorEvent e) const {
    return std::find(events.begin(), events.end(), e) != events.end();
  }

  static void checkSane(const SupervisorDecision& d) {
    const CrazyflieCommand& c = d.command;
    ASSERT_TRUE(std::isfinite(c.roll_rad) && std::isfinite(c.pitch_rad) &&
                std::isfinite(c.yaw_rate_radps) && std::isfinite(c.thrust_pwm));
    ASSERT_GE(c.thrust_pwm, 0.0);
    ASSERT_LE(c.thrust_pwm, 60000.0);
    if (d.mode == FlightMode::kDisarmed || d.mode == FlightMode::kEmergency) {
      ASSERT_EQ(c.roll_rad, 0.0);
      ASSERT_EQ(c.pitch_rad, 0.0);
      ASSERT_EQ(c.yaw_rate_radps, 0.0);
      ASSERT_EQ(c.thrust_pwm, 0.0);
      ASSERT_FALSE(d.rectify);
    }
    ASSERT_LE(d.num_events, kMaxSupervisorEvents);
    ASSERT_NE(d.reason, nullptr);
  }

  FlightSupervisor& supervisor() { return supervisor_; }
  std::vector<SupervisorEvent> events;

 private:
  JoystickMapping mapping_;
  FlightSupervisor supervisor_;
};

double hoverPwm() { return thrustToPwm(crazyflie2ThrustMap(), kMass_kg * kGravity_mps2); }

TEST(SupervisorParams, ZeroStructFailsValidStructPasses) {
  EXPECT_TRUE(supervisorParams().validate().empty());
  const std::vector<std::string> errors = SupervisorParams{}.validate();
  for (const char* key :
       {"pose_timeout_s", "joy_timeout_s", "descent_thrust_fraction", "descent_duration_s",
        "descent_speed_mps", "landed_height_m", "descent_timeout_s", "hold_kp_per_s2",
        "hold_kd_per_s", "hold_max_accel_mps2", "rectifier_failure_timeout_s",
        "yaw_hold.kp_per_s"}) {
    EXPECT_TRUE(std::any_of(errors.begin(), errors.end(), [&](const std::string& e) {
      return e.rfind(std::string(key) + ": ", 0) == 0;
    })) << key;
  }
  SupervisorParams p = supervisorParams();
  p.descent_thrust_fraction = 1.0;  // would not descend
  EXPECT_FALSE(p.validate().empty());
  p = supervisorParams();
  p.hold_max_accel_mps2 = 10.0;  // could ask for negative thrust
  EXPECT_FALSE(p.validate().empty());
  p = supervisorParams();
  p.pose_timeout_s = kNaN;
  EXPECT_FALSE(p.validate().empty());
  p = supervisorParams();
  p.hold_kp_per_s2 = 1e300;  // a height hold no vehicle can follow
  EXPECT_EQ(p.validate(), std::vector<std::string>{"hold_kp_per_s2: must be in (0, 100]"});
  p = supervisorParams();
  p.hold_kd_per_s = 21.0;
  EXPECT_EQ(p.validate(), std::vector<std::string>{"hold_kd_per_s: must be in (0, 20]"});
}

TEST(FlightSupervisor, StartsDisarmedWithZeroThrust) {
  Harness h;
  h.sticks.thrust_pwm = 40000.0;  // stick up: still nothing
  h.joystick_connected = false;
  for (int i = 0; i < 50; ++i) {
    const SupervisorDecision& d = h.tick();
    EXPECT_EQ(d.mode, FlightMode::kDisarmed);
    EXPECT_FALSE(d.rectify);
    EXPECT_EQ(d.command.thrust_pwm, 0.0);
  }
  h.joystick_connected = true;
  const SupervisorDecision d = h.run(50);
  EXPECT_EQ(d.mode, FlightMode::kDisarmed);
  EXPECT_STREQ(d.reason, "disarmed");
  EXPECT_EQ(h.rectifier_calls, 0);
  EXPECT_TRUE(h.events.empty());
}

TEST(FlightSupervisor, ArmButtonHeldAtStartIsOnlyABaseline) {
  Harness h;
  h.arm = true;
  h.run(20);
  EXPECT_EQ(h.supervisor().mode(), FlightMode::kDisarmed);
  h.arm = false;
  h.run(1);
  h.arm = true;
  EXPECT_EQ(h.tick().mode, FlightMode::kArmed);
}

TEST(FlightSupervisor, ArmRefusedForEachReason) {
  const auto attempt = [](Harness& h) {
    h.run(2);
    const SupervisorDecision d = h.pressArm();
    h.run(1);
    return d;
  };
  const auto expectRefused = [](const SupervisorDecision& d, ArmRefusal why) {
    EXPECT_EQ(d.mode, FlightMode::kDisarmed);
    EXPECT_EQ(d.arm_refusal, why);
    EXPECT_FALSE(d.just_armed);
    EXPECT_EQ(d.command.thrust_pwm, 0.0);
    expectOnlyEvent(d, SupervisorEvent::kArmRefused);
    EXPECT_STREQ(d.events[0].message, toString(why));
  };
  {
    Harness h;
    h.sticks.thrust_pwm = 20000.0;
    expectRefused(attempt(h), ArmRefusal::kThrustStickNotLow);
    EXPECT_STREQ(toString(ArmRefusal::kThrustStickNotLow), "arm refused: thrust stick not low");
  }
  {
    Harness h;
    h.estimator_initialized = false;
    h.pose_age_s = std::numeric_limits<double>::infinity();
    expectRefused(attempt(h), ArmRefusal::kNoPose);
  }
  {
    Harness h;
    h.pose_age_s = 0.15;
    expectRefused(attempt(h), ArmRefusal::kPoseStale);
  }
  {
    Harness h;
    h.state.velocity_mps.x() = kNaN;
    expectRefused(attempt(h), ArmRefusal::kPoseStale);
  }
  {
    Harness h;
    h.pose_age_s = -0.5;  // stamped in the future: the clocks disagree
    expectRefused(attempt(h), ArmRefusal::kPoseStale);
  }
  {
    Harness h;
    h.joystick_delay_s = 0.6;  // messages arrive, but were received long ago
    expectRefused(attempt(h), ArmRefusal::kJoystickStale);
  }
  {
    Harness h(/*checks_ok=*/false);
    expectRefused(attempt(h), ArmRefusal::kChecksFailed);
  }
  {
    Harness h;
    h.disarm = true;
    expectRefused(attempt(h), ArmRefusal::kDisarmHeld);
  }
  // And each refusal leaves it arm-able once the reason is gone.
  Harness h;
  h.sticks.thrust_pwm = 20000.0;
  attempt(h);
  h.sticks.thrust_pwm = 0.0;
  EXPECT_EQ(attempt(h).mode, FlightMode::kArmed);
}

TEST(FlightSupervisor, ArmFliesRectifiedPilotCommandThenDisarm) {
  Harness h;
  h.armAndRamp();
  EXPECT_EQ(h.rectifier_resets, 1);
  EXPECT_TRUE(h.saw(SupervisorEvent::kArmed));
  h.sticks = CrazyflieCommand{10.0 * kDeg, -5.0 * kDeg, 0.0, 45000.0};
  const SupervisorDecision d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kArmed);
  EXPECT_FALSE(d.just_armed);
  EXPECT_TRUE(d.rectify);
  EXPECT_STREQ(d.reason, "armed");
  EXPECT_NEAR(d.command.roll_rad, 10.0 * kDeg, 1e-6);
  EXPECT_NEAR(d.command.pitch_rad, -5.0 * kDeg, 1e-6);
  EXPECT_NEAR(d.command.thrust_pwm, 45000.0, 0.05);
  EXPECT_EQ(h.rectifier_resets, 1);
  EXPECT_EQ(d.command.roll_rad, h.last_rectifier_input.roll_rad);  // what was rectified

  h.disarm = true;
  const SupervisorDecision off = h.tick();
  expectMotorsOff(off, FlightMode::kDisarmed);
  expectOnlyEvent(off, SupervisorEvent::kDisarmedByButton);
  h.disarm = false;
  EXPECT_EQ(h.run(10).mode, FlightMode::kDisarmed);  // stays off with the stick up
}

TEST(FlightSupervisor, YawHoldReplacesCentredYawStick) {
  Harness h;
  h.state.yaw_rad = 0.3;
  h.armNow();
  h.sticks.thrust_pwm = 40000.0;
  SupervisorDecision d = h.tick();
  EXPECT_LT(d.command.yaw_rate_radps, -0.3);  // turns back towards the setpoint 0
  h.sticks.yaw_rate_radps = 100.0 * kDeg;
  d = h.tick();
  EXPECT_NEAR(d.command.yaw_rate_radps, 100.0 * kDeg, 1e-5);  // stick passes through
}

TEST(FlightSupervisor, EmergencyIsLatched) {
  Harness h;
  h.flyArmed(10, 40000.0);
  h.emergency = true;
  const SupervisorDecision d = h.tick();
  expectMotorsOff(d, FlightMode::kEmergency);
  expectOnlyEvent(d, SupervisorEvent::kEmergency);
  h.run(10);
  h.emergency = false;
  h.sticks.thrust_pwm = 0.0;
  h.run(5);
  h.disarm = true;
  EXPECT_EQ(h.run(5).mode, FlightMode::kEmergency);
  h.disarm = false;
  h.run(1);
  const SupervisorDecision again = h.pressArm();
  EXPECT_EQ(again.mode, FlightMode::kEmergency);
  EXPECT_EQ(again.arm_refusal, ArmRefusal::kEmergencyLatched);
  EXPECT_EQ(h.run(1000).mode, FlightMode::kEmergency);
  EXPECT_EQ(std::count(h.events.begin(), h.events.end(), SupervisorEvent::kEmergency), 1);
}

TEST(FlightSupervisor, EmergencyFromDisarmedAndFromFailsafe) {
  Harness a;
  a.run(2);
  a.emergency = true;
  EXPECT_EQ(a.tick().mode, FlightMode::kEmergency);
  Harness b;
  b.armNow();
  b.pose_age_s = 1.0;
  EXPECT_EQ(b.tick().mode, FlightMode::kFailsafe);
  b.emergency = true;
  const SupervisorDecision d = b.tick();
  expectMotorsOff(d, FlightMode::kEmergency);
}

/// The landing's command for the harness's state and disturbance, landing_s into the landing.
CrazyflieCommand expectedLanding(const Harness& h, double landing_s) {
  return landingCommand(supervisorParams().landing(),
                        LearnedVehicle::fromDisturbance(kMass_kg, h.disturbance),
                        crazyflie2ThrustMap(), h.state, landing_s);
}

void expectCommand(const CrazyflieCommand& got, const CrazyflieCommand& want) {
  EXPECT_EQ(got.roll_rad, want.roll_rad);
  EXPECT_EQ(got.pitch_rad, want.pitch_rad);
  EXPECT_EQ(got.yaw_rate_radps, want.yaw_rate_radps);
  EXPECT_EQ(got.thrust_pwm, want.thrust_pwm);
}

TEST(FlightSupervisor, PoseTimeoutStartsTheLandingOnTheModel) {
  // GIVEN an armed vehicle flying fast, WHEN no pose is accepted for more than pose_timeout_s,
  // THEN the pose-lost landing flies landingCommand() on the (coasting) state with the learned
  // disturbance, not rectified, with zero yaw rate.
  Harness h;
  h.armNow();
  h.sticks = CrazyflieCommand{20.0 * kDeg, 10.0 * kDeg, 50.0 * kDeg, 50000.0};
  h.run(20);
  EXPECT_NEAR(h.supervisor().descentPwm(),
              thrustToPwm(crazyflie2ThrustMap(), 0.85 * kMass_kg * kGravity_mps2), 1e-9);
  EXPECT_NEAR(h.supervisor().hoverPwm(), hoverPwm(), 1e-9);

  // Still fresh at 0.1 s, lost above it.
  h.pose_age_s = 0.1;
  EXPECT_EQ(h.tick().mode, FlightMode::kArmed);
  h.pose_age_s = 0.11;
  h.last_check = PoseCheck::kJump;
  h.state.coasting = true;
  h.state.velocity_mps = Eigen::Vector3d(1.2, -0.4, 0.3);
  h.disturbance = Eigen::Vector3d(0.2, 0.1, 1.3);
  const double t_loss = h.t;
  SupervisorDecision d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kFailsafe);
  EXPECT_EQ(d.cause, FailsafeCause::kPoseLost);
  EXPECT_EQ(d.phase, FailsafePhase::kDescent);
  expectOnlyEvent(d, SupervisorEvent::kFailsafePoseLost);
  EXPECT_STREQ(d.events[0].message, "failsafe: pose lost (poses rejected: position jumps)");
  EXPECT_STREQ(d.reason, "failsafe: pose lost, landing on the model (braking, level, descending)");
  EXPECT_FALSE(d.rectify);
  expectCommand(d.command, expectedLanding(h, 0.0));
  EXPECT_LT(d.command.pitch_rad, 0.0);  // braking against +x
  const int calls = h.rectifier_calls;
  for (int i = 0; i < 100; ++i) {
    h.state.velocity_mps *= 0.95;
    d = h.tick();
    ASSERT_EQ(d.mode, FlightMode::kFailsafe);
    expectCommand(d.command, expectedLanding(h, h.t - kDt - t_loss));
  }
  EXPECT_EQ(h.rectifier_calls, calls);
}

TEST(FlightSupervisor, PoseLostLandingWithoutPosesEndsTouchdownWaitAfterTheModelReachesTheGround) {
  Harness h;
  h.flyArmed(20);
  h.pose_age_s = 0.2;
  h.state.coasting = true;
  h.state.position_m.z() = 0.5;
  h.state.velocity_mps = Eigen::Vector3d(0.0, 0.0, -0.3);
  ASSERT_EQ(h.tick().cause, FailsafeCause::kPoseLost);
  // The model's height falls below landed_height_m (0.1 m) at t_low; touchdown_wait_s (1 s)
  // later the motors stop.
  while (h.state.position_m.z() >= 0.1) {
    h.state.position_m.z() -= 0.3 * kDt;
    ASSERT_EQ(h.tick().mode, FlightMode::kFailsafe);
  }
  const double t_low = h.t;
  SupervisorDecision d = h.tick();
  while (d.mode == FlightMode::kFailsafe && h.t < t_low + 5.0) {
    h.state.position_m.z() -= 0.3 * kDt;
    d = h.tick();
  }
  EXPECT_EQ(d.mode, FlightMode::kDisarmed);
  EXPECT_NEAR(h.t - kDt - t_low, 1.0, kDt + 1e-9);
  expectOnlyEvent(d, SupervisorEvent::kDescentFinished);
  EXPECT_EQ(d.command.thrust_pwm, 0.0);
  EXPECT_EQ(h.run(20).mode, FlightMode::kDisarmed);  // re-arm needed
}

TEST(FlightSupervisor, PosesBackDuringTheLandingItLandsOnThemAndStopsOnTheGround) {
  // GIVEN the pose-lost landing, WHEN fresh poses come back, THEN it says so once, lands on
  // them (the same law on the measured state), and stops the motors only once the height is
  // below landed_height_m and the descent has stopped: on the ground, not in the air.
  Harness h;
  h.flyArmed(20);
  h.pose_age_s = 0.3;
  h.state.coasting = true;
  const double t_loss = h.t;
  ASSERT_EQ(h.tick().cause, FailsafeCause::kPoseLost);
  h.run(10);
  h.pose_age_s = 0.005;
  h.state.coasting = false;
  h.state.position_m.z() = 0.4;
  SupervisorDecision d = h.tick();
  expectOnlyEvent(d, SupervisorEvent::kPoseBack);
  EXPECT_STREQ(d.reason, "failsafe: pose lost, landing on the poses that came back");
  // Descending through landed_height_m at the descent speed: still landing.
  h.state.velocity_mps.z() = -0.3;
  h.state.position_m.z() = 0.05;
  d = h.run(30);
  EXPECT_EQ(d.mode, FlightMode::kFailsafe);
  expectCommand(d.command, expectedLanding(h, h.t - kDt - t_loss));
  EXPECT_EQ(std::count(h.events.begin(), h.events.end(), SupervisorEvent::kPoseBack), 1);
  // On the ground: the descent stops.
  h.state.velocity_mps.z() = 0.0;
  h.state.position_m.z() = 0.0;
  d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kDisarmed);
  expectOnlyEvent(d, SupervisorEvent::kLanded);
}

TEST(FlightSupervisor, LandingTimesOutAndWithoutAnyStateDescendsOpenLoop) {
  {
    // A landing that never gets down (the state stays at 0.8 m) ends after descent_timeout_s.
    Harness h;
    h.armNow();
    h.pose_age_s = 0.2;
    h.state.coasting = true;
    const double t_loss = h.t;
    SupervisorDecision d = h.tick();
    while (d.mode == FlightMode::kFailsafe && h.t < 20.0) d = h.tick();
    EXPECT_EQ(d.events[0].event, SupervisorEvent::kDescentTimedOut);
    EXPECT_NEAR(h.t - kDt - t_loss, 8.0, kDt + 1e-9);
  }
  {
    // No pose at all (age +inf): level, the open-loop descent thrust, for descent_duration_s.
    Harness h;
    h.armNow();
    h.pose_age_s = std::numeric_limits<double>::infinity();
    h.estimator_initialized = false;
    const double t_loss = h.t;
    SupervisorDecision d = h.tick();
    EXPECT_EQ(d.cause, FailsafeCause::kPoseLost);
    while (d.mode == FlightMode::kFailsafe && h.t < 20.0) {
      expectCommand(d.command, CrazyflieCommand{0.0, 0.0, 0.0, h.supervisor().descentPwm()});
      d = h.tick();
    }
    EXPECT_EQ(d.events[0].event, SupervisorEvent::kDescentFinished);
    EXPECT_NEAR(h.t - kDt - t_loss, 3.0, kDt + 1e-9);
  }
}

TEST(FlightSupervisor, CoastingCapsThePilotsTiltStopsTheYawAndRefusesArming) {
  Harness h;
  h.armAndRamp();
  h.sticks = CrazyflieCommand{20.0 * kDeg, -15.0 * kDeg, 0.0, 42000.0};
  h.state.yaw_rad = 0.5;  // off the hold's setpoint: the hold turns the vehicle
  SupervisorDecision d = h.run(5);
  EXPECT_NE(d.command.yaw_rate_radps, 0.0);
  EXPECT_NEAR(d.command.roll_rad, 20.0 * kDeg, 1e-6);
  h.state.coasting = true;
  h.pose_age_s = 0.05;
  d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kArmed);
  EXPECT_TRUE(d.coasting);
  EXPECT_TRUE(d.pilot_tilt_capped);
  EXPECT_TRUE(d.rectify);
  EXPECT_EQ(h.last_rectifier_input.roll_rad, 10.0 * kDeg);
  EXPECT_EQ(h.last_rectifier_input.pitch_rad, -10.0 * kDeg);
  EXPECT_EQ(h.last_rectifier_input.yaw_rate_radps, 0.0);
  EXPECT_NEAR(h.last_rectifier_input.thrust_pwm, 42000.0, 1.0);
  EXPECT_STREQ(d.reason, "armed, coasting through a mocap gap (pilot's tilt capped, no yaw)");
  // Within the cap nothing is capped.
  h.sticks = CrazyflieCommand{5.0 * kDeg, -5.0 * kDeg, 0.0, 42000.0};
  d = h.run(2);
  EXPECT_FALSE(d.pilot_tilt_capped);
  EXPECT_NEAR(h.last_rectifier_input.roll_rad, 5.0 * kDeg, 1e-6);
  // Fresh poses again: the pilot's full command and the yaw hold.
  h.state.coasting = false;
  h.sticks = CrazyflieCommand{20.0 * kDeg, -15.0 * kDeg, 0.0, 42000.0};
  d = h.tick();
  EXPECT_FALSE(d.coasting);
  EXPECT_NEAR(h.last_rectifier_input.roll_rad, 20.0 * kDeg, 1e-6);
  EXPECT_NE(h.last_rectifier_input.yaw_rate_radps, 0.0);
  // Arming on a coasting state is refused as a stale pose.
  h.disarm = true;
  h.tick();
  h.disarm = false;
  h.state.coasting = true;
  h.sticks.thrust_pwm = 0.0;
  h.run(2);
  h.arm = true;
  d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kDisarmed);
  EXPECT_EQ(d.arm_refusal, ArmRefusal::kPoseStale);
}

// Vertical motion of a level vehicle under the commanded thrust (eq. (13)), updating the state
// the harness feeds back. z is clamped at the floor.
void verticalPlant(Harness* h, const SupervisorDecision& d) {
  const double accel =
      pwmToThrust(crazyflie2ThrustMap(), d.command.thrust_pwm) / kMass_kg - kGravity_mps2;
  double& vz = h->state.velocity_mps.z();
  double& z = h->state.position_m.z();
  vz += kDt * accel;
  z += kDt * vz;
  if (z < 0.0) {
    z = 0.0;
    vz = std::max(vz, 0.0);
  }
}

TEST(FlightSupervisor, JoystickTimeoutHoldsHeightThenDescendsAndLands) {
  Harness h;
  h.armNow();
  h.sticks = CrazyflieCommand{5.0 * kDeg, 0.0, 0.0, 42000.0};
  h.run(10);
  h.joystick_connected = false;  // the pad goes silent
  const double t_last = h.t - kDt;
  SupervisorDecision d;
  do {
    d = h.tick();
  } while (d.mode == FlightMode::kArmed && h.t < 5.0);
  EXPECT_NEAR(h.t - kDt - t_last, 0.5, kDt + 1e-9);  // just above joy_timeout_s
  EXPECT_EQ(d.cause, FailsafeCause::kJoystickLost);
  EXPECT_EQ(d.phase, FailsafePhase::kHold);
  expectOnlyEvent(d, SupervisorEvent::kFailsafeJoystickLost);
  EXPECT_TRUE(d.rectify);  // the hold goes through the rectifier
  EXPECT_EQ(d.command.roll_rad, 0.0);
  EXPECT_EQ(d.command.pitch_rad, 0.0);
  // At the held height and at rest: hover thrust.
  EXPECT_NEAR(d.command.thrust_pwm, hoverPwm(), 1e-6);
  const double t_hold = h.t - kDt;

  // Thrust responds to the height error with the right sign, and to the vertical speed.
  h.state.position_m.z() = 0.7;  // 10 cm low
  const double low = h.tick().command.thrust_pwm;
  h.state.position_m.z() = 0.9;  // 10 cm high
  const double high = h.tick().command.thrust_pwm;
  h.state.position_m.z() = 0.8;
  h.state.velocity_mps.z() = 0.2;  // climbing
  const double climbing = h.tick().command.thrust_pwm;
  EXPECT_GT(low, hoverPwm() + 100.0);
  EXPECT_LT(high, hoverPwm() - 100.0);
  EXPECT_LT(climbing, hoverPwm() - 100.0);
  // Saturated PD: thrust m(g ± max accel).
  h.state.velocity_mps.z() = 0.0;
  h.state.position_m.z() = -5.0;
  EXPECT_NEAR(h.tick().command.thrust_pwm,
              thrustToPwm(crazyflie2ThrustMap(), kMass_kg * (kGravity_mps2 + 3.0)), 1e-6);
  h.state.position_m.z() = 0.8;

  // Fly the hold and the descent on the vertical plant.
  double t_descent = -1.0;
  int descent_calls = -1;
  double min_thrust = 1e9;
  while (h.supervisor().mode() == FlightMode::kFailsafe && h.t < 30.0) {
    d = h.tick();
    if (d.phase == FailsafePhase::kDescent && t_descent < 0.0) {
      t_descent = h.t - kDt;
      descent_calls = h.rectifier_calls;
      EXPECT_TRUE(h.saw(SupervisorEvent::kDescentStarted));
      EXPECT_STREQ(d.reason, "failsafe: joystick lost, descending");
    }
    if (d.mode == FlightMode::kFailsafe) {
      EXPECT_EQ(d.command.roll_rad, 0.0);
      EXPECT_EQ(d.command.pitch_rad, 0.0);
      if (d.phase == FailsafePhase::kHold) {
        EXPECT_NEAR(h.state.position_m.z(), 0.8, 0.01);
      } else {
        EXPECT_FALSE(d.rectify);
        min_thrust = std::min(min_thrust, d.command.thrust_pwm);
      }
    }
    verticalPlant(&h, d);
  }
  EXPECT_NEAR(t_descent - t_hold, 2.0, kDt + 1e-9);  // joy_lost_hold_s
  EXPECT_EQ(d.mode, FlightMode::kDisarmed);
  EXPECT_TRUE(h.saw(SupervisorEvent::kLanded));
  EXPECT_FALSE(h.saw(SupervisorEvent::kDescentTimedOut));
  // 0.8 m at 0.3 m/s, plus the PD's lag: it disarms on the ground, where the descent stopped,
  // not at landed_height_m while still sinking (which dropped it the last 10 cm at 1.5 m/s).
  EXPECT_NEAR(h.t - t_descent, 0.8 / 0.3, 0.5);
  EXPECT_EQ(h.state.position_m.z(), 0.0);
  EXPECT_GT(h.state.velocity_mps.z(), -0.15);
  EXPECT_GT(min_thrust, 0.0);
  EXPECT_EQ(h.rectifier_calls, descent_calls);  // the descent is not rectified
}

TEST(FlightSupervisor, DisarmButtonCutsThrustDuringFailsafe) {
  Harness h;
  h.flyArmed(5);
  h.pose_age_s = 1.0;
  EXPECT_EQ(h.tick().cause, FailsafeCause::kPoseLost);
  h.disarm = true;
  const SupervisorDecision d = h.tick();
  expectMotorsOff(d, FlightMode::kDisarmed);
  EXPECT_EQ(d.events[0].event, SupervisorEvent::kDisarmedByButton);
}

TEST(FlightSupervisor, JoystickLostDescentTimesOut) {
  Harness h;
  h.flyArmed(5);
  h.joystick_connected = false;
  // z never changes (e.g. resting on an obstacle above landed_height_m).
  SupervisorDecision d;
  double t_descent = -1.0;
  while (h.supervisor().mode() != FlightMode::kDisarmed && h.t < 30.0) {
    d = h.tick();
    if (d.phase == FailsafePhase::kDescent && t_descent < 0.0) t_descent = h.t - kDt;
  }
  EXPECT_TRUE(h.saw(SupervisorEvent::kDescentTimedOut));
  EXPECT_NEAR(h.t - kDt - t_descent, 8.0, kDt + 1e-9);
}

TEST(FlightSupervisor, JoystickReturningDuringHoldRearmsNotDuringDescent) {
  Harness h;
  h.flyArmed(5);
  h.joystick_connected = false;
  h.run(100);  // 1 s: in the hold
  ASSERT_EQ(h.supervisor().decision().phase, FailsafePhase::kHold);
  h.joystick_connected = true;
  const SupervisorDecision d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kArmed);
  EXPECT_FALSE(d.just_armed);  // engagement is kept: same flight
  expectOnlyEvent(d, SupervisorEvent::kJoystickRecovered);
  EXPECT_NEAR(d.command.thrust_pwm, 42000.0, 0.05);
  EXPECT_EQ(h.rectifier_resets, 1);

  h.joystick_connected = false;
  h.run(300);  // 0.5 s to the loss + 2 s hold + some descent
  ASSERT_EQ(h.supervisor().decision().phase, FailsafePhase::kDescent);
  h.joystick_connected = true;
  const SupervisorDecision later = h.run(20);
  EXPECT_EQ(later.mode, FlightMode::kFailsafe);
  EXPECT_EQ(later.cause, FailsafeCause::kJoystickLost);
  // Arming is refused while the failsafe runs; disarm works.
  h.arm = true;
  EXPECT_EQ(h.tick().arm_refusal, ArmRefusal::kInFailsafe);
  h.arm = false;
  h.disarm = true;
  EXPECT_EQ(h.tick().mode, FlightMode::kDisarmed);
}

TEST(FlightSupervisor, InvalidJoystickDoesNotRefreshAge) {
  Harness h;
  h.armAndRamp();
  h.sticks.thrust_pwm = 42000.0;
  h.run(5);
  h.joystick_corrupt = true;
  SupervisorDecision d = h.tick();
  EXPECT_TRUE(d.joystick_rejected);
  EXPECT_EQ(d.joystick_error, JoystickError::kNonFiniteAxis);
  EXPECT_EQ(d.mode, FlightMode::kArmed);
  EXPECT_NEAR(d.command.thrust_pwm, 42000.0, 0.05);  // the last valid command
  int ticks = 1;
  while (d.mode == FlightMode::kArmed && ticks < 200) {
    d = h.tick();
    EXPECT_TRUE(d.joystick_rejected);
    ++ticks;
  }
  EXPECT_EQ(d.cause, FailsafeCause::kJoystickLost);
  EXPECT_NEAR(ticks * kDt, 0.5, 2 * kDt);
  // Emergency acts even in a corrupt message (an emergency request is never dropped).
  h.emergency = true;
  EXPECT_EQ(h.tick().mode, FlightMode::kEmergency);
}

// B (emergency) and Back (disarm) in a message whose axes are invalid used to be
// dropped with the message, and the emergency waited for the joystick-lost landing.
TEST(FlightSupervisor, EmergencyAndDisarmActFromAMessageWithInvalidAxes) {
  {
    Harness h;
    h.flyArmed(5);
    h.joystick_corrupt = true;  // NaN thrust axis
    h.disarm = true;
    const SupervisorDecision d = h.tick();
    EXPECT_TRUE(d.joystick_rejected);
    EXPECT_EQ(d.mode, FlightMode::kDisarmed);
    EXPECT_TRUE(h.saw(SupervisorEvent::kDisarmedByButton));
    EXPECT_EQ(d.command.thrust_pwm, 0.0);
    // The arm button of a corrupt message never arms (its sticks are unknown).
    h.disarm = false;
    h.sticks.thrust_pwm = 0.0;
    h.run(2);
    h.arm = true;
    EXPECT_EQ(h.tick().mode, FlightMode::kDisarmed);
    EXPECT_EQ(std::count(h.events.begin(), h.events.end(), SupervisorEvent::kArmed), 1);
  }
  {
    Harness h;
    h.flyArmed(5);
    h.joystick_corrupt = true;
    h.emergency = true;
    const SupervisorDecision d = h.tick();
    expectMotorsOff(d, FlightMode::kEmergency);
    EXPECT_TRUE(h.saw(SupervisorEvent::kEmergency));
  }
  {
    // The same from the joystick-lost hold, where the emergency used to wait for the landing.
    Harness h;
    h.armNow();
    h.sticks.thrust_pwm = 42000.0;
    h.joystick_corrupt = true;
    SupervisorDecision d = h.run(60);
    ASSERT_EQ(d.cause, FailsafeCause::kJoystickLost);
    h.emergency = true;
    d = h.tick();
    EXPECT_EQ(d.mode, FlightMode::kEmergency);
  }
}

TEST(FlightSupervisor, PoseLostDuringJoystickHoldSwitchesToTheLanding) {
  Harness h;
  h.flyArmed(5);
  h.joystick_connected = false;
  h.run(60);
  ASSERT_EQ(h.supervisor().decision().cause, FailsafeCause::kJoystickLost);
  h.estimator_initialized = false;  // restarted: the state is its first pose's
  const SupervisorDecision d = h.tick();
  EXPECT_EQ(d.cause, FailsafeCause::kPoseLost);
  EXPECT_FALSE(d.rectify);
  expectCommand(d.command, expectedLanding(h, 0.0));
  EXPECT_STREQ(d.events[0].message, "failsafe: pose lost (estimator not initialised)");
}

TEST(FlightSupervisor, RelaxedQpStaysArmedAndIsCounted) {
  Harness h;
  h.armNow();
  h.sticks.thrust_pwm = 42000.0;
  while (h.t < 1.2) h.tick();  // the second 1 s window started near t = 1
  h.rectifier = FakeRectifier::kRelaxed;
  SupervisorDecision d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kArmed);
  EXPECT_TRUE(d.qp_relaxed);
  EXPECT_EQ(d.command.roll_rad, 0.1);  // the rectifier's minimum-violation command
  h.run(49);                           // 50 relaxed steps, all in that window
  h.rectifier = FakeRectifier::kPassThrough;
  while (h.t < 2.5) d = h.tick();
  EXPECT_FALSE(d.qp_relaxed);
  EXPECT_EQ(d.mode, FlightMode::kArmed);
  EXPECT_EQ(d.relaxed_steps_last_second, 50);
  while (h.t < 3.5) d = h.tick();
  EXPECT_EQ(d.relaxed_steps_last_second, 0);
}

TEST(FlightSupervisor, UnusableRectifierResultLevelsThenFailsafe) {
  for (FakeRectifier kind :
       {FakeRectifier::kInvalidQp, FakeRectifier::kNonFinite, FakeRectifier::kNotRun}) {
    Harness h;
    h.armNow();
    h.sticks = CrazyflieCommand{20.0 * kDeg, 0.0, 0.0, 55000.0};
    h.run(5);
    h.rectifier = kind;
    SupervisorDecision d = h.tick();
    EXPECT_EQ(d.mode, FlightMode::kArmed);
    EXPECT_TRUE(d.rectifier_failed);
    expectCommand(d.command, expectedLanding(h, 0.0));
    // One good step clears the streak.
    h.rectifier = FakeRectifier::kPassThrough;
    d = h.tick();
    EXPECT_FALSE(d.rectifier_failed);
    EXPECT_NEAR(d.command.roll_rad, 20.0 * kDeg, 1e-6);
    // A lasting failure becomes the rectifier failsafe after 0.1 s.
    h.rectifier = kind;
    int ticks = 0;
    while (d.mode == FlightMode::kArmed && ticks < 100) {
      d = h.tick();
      ++ticks;
    }
    EXPECT_EQ(ticks, 11);  // failures at 0, 0.01, ..., 0.10 s
    EXPECT_EQ(d.cause, FailsafeCause::kRectifierFailed);
    EXPECT_STREQ(d.reason, "failsafe: rectifier failed, landing on the estimate");
    expectCommand(d.command, expectedLanding(h, 0.0));
    EXPECT_TRUE(h.saw(SupervisorEvent::kFailsafeRectifierFailed));
    // It lands on the estimate: down on the ground, the descent stopped, it disarms.
    h.rectifier = FakeRectifier::kPassThrough;
    d = h.run(50);
    EXPECT_EQ(d.mode, FlightMode::kFailsafe);
    EXPECT_FALSE(d.rectify);
    h.state.position_m.z() = 0.02;
    d = h.tick();
    EXPECT_EQ(d.mode, FlightMode::kDisarmed);
    EXPECT_EQ(d.events[0].event, SupervisorEvent::kLanded);
  }
}

TEST(FlightSupervisor, NonMonotonicAndNonFiniteTime) {
  Harness h;
  h.armNow();
  h.sticks.thrust_pwm = 42000.0;
  h.joystick_connected = false;
  h.t = kNaN;
  const SupervisorDecision d = h.run(100);  // time does not advance: no timeout
  EXPECT_EQ(d.mode, FlightMode::kArmed);
}

// Random inputs of every kind: the command is always finite and in range, the mode machine never
// skips the rules checked by Harness::checkSane.
TEST(FlightSupervisor, FuzzEveryOutputFiniteAndInRange) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Harness h;
    const FakeRectifier kinds[] = {FakeRectifier::kPassThrough, FakeRectifier::kRelaxed,
                                   FakeRectifier::kInvalidQp, FakeRectifier::kNonFinite,
                                   FakeRectifier::kNotRun};
    int armed_ticks = 0;
    for (int i = 0; i < 20000; ++i) {
      if (unit(rng) < 0.05) {
        h.sticks =
            CrazyflieCommand{(unit(rng) - 0.5) * 1.2, (unit(rng) - 0.5) * 1.2,
                             (unit(rng) - 0.5) * 7.0, unit(rng) < 0.3 ? 0.0 : unit(rng) * 60000.0};
      }
      h.arm = unit(rng) < 0.02;
      h.disarm = unit(rng) < 0.002;
      h.emergency = seed == 4 && unit(rng) < 0.0002;
      h.joystick_connected = unit(rng) < 0.9 || (i / 500) % 2 == 0;
      h.joystick_corrupt = unit(rng) < 0.02;
      h.estimator_initialized = unit(rng) < 0.999;
      h.pose_age_s = unit(rng) < 0.01 ? 0.5 : 0.005;
      h.state.position_m = Eigen::Vector3d(unit(rng), unit(rng), 2.0 * unit(rng));
      h.state.velocity_mps = Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
      if (unit(rng) < 0.001) h.state.position_m.z() = kNaN;
      h.state.yaw_rad = (unit(rng) - 0.5) * 7.0;
      h.rectifier = unit(rng) < 0.9 ? FakeRectifier::kPassThrough : kinds[i % 5];
      const SupervisorDecision& d = h.tick();  // checkSane runs inside
      if (d.mode == FlightMode::kArmed) ++armed_ticks;
      if (::testing::Test::HasFatalFailure()) return;
    }
    if (seed != 4) {
      EXPECT_GT(armed_ticks, 100) << seed;  // the fuzz reaches the armed mode
    }
  }
}

}  // namespace
}  // namespace cbf_teleop

namespace cbf_teleop {
namespace {

LinkObservation linkWith(int subscribers, bool message_required, double message_age_s) {
  LinkObservation l;
  l.checked = true;
  l.cmd_subscribers = subscribers;
  l.message_required = message_required;
  l.message_age_s = message_age_s;
  return l;
}

TEST(JudgeLink, EachState) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(judgeLink(LinkObservation{}, 0.5), LinkState::kNotChecked);
  EXPECT_EQ(judgeLink(linkWith(0, false, 0.0), 0.5), LinkState::kNoSubscriber);
  EXPECT_EQ(judgeLink(linkWith(0, true, 0.0), 0.5), LinkState::kNoSubscriber);
  EXPECT_EQ(judgeLink(linkWith(1, false, inf), 0.5), LinkState::kPresent);
  EXPECT_EQ(judgeLink(linkWith(1, true, inf), 0.5), LinkState::kNoDriverMessage);
  EXPECT_EQ(judgeLink(linkWith(1, true, kNaN), 0.5), LinkState::kNoDriverMessage);
  EXPECT_EQ(judgeLink(linkWith(2, true, 0.5), 0.5), LinkState::kPresent);
  EXPECT_EQ(judgeLink(linkWith(2, true, 0.51), 0.5), LinkState::kDriverMessageStale);
  EXPECT_TRUE(linkPresent(LinkState::kNotChecked));
  EXPECT_FALSE(linkPresent(LinkState::kDriverMessageStale));
}

TEST(SupervisorParams, LinkTimeoutAndThrustSlewRanges) {
  SupervisorParams p = supervisorParams();
  p.link_timeout_s = 0.0;
  p.arm_thrust_slew_pwm_per_s = 999.0;
  const std::vector<std::string> e = p.validate();
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0], "link_timeout_s: must be in (0, 2]");
  EXPECT_EQ(e[1], "arm_thrust_slew_pwm_per_s: must be in [1000, 1e6]");
  p.link_timeout_s = 2.0;
  p.arm_thrust_slew_pwm_per_s = 1e6;
  EXPECT_TRUE(p.validate().empty());
}

// Armed with no vehicle, then a late connection flew the armed command.
TEST(FlightSupervisor, NoLinkRefusesArmingAndSaysWhy) {
  Harness h;
  h.link = linkWith(0, false, 0.0);
  SupervisorDecision d = h.run(3);
  EXPECT_EQ(d.link, LinkState::kNoSubscriber);
  EXPECT_EQ(d.not_ready, ArmRefusal::kNoLink);
  d = h.pressArm();
  EXPECT_EQ(d.mode, FlightMode::kDisarmed);
  EXPECT_EQ(d.arm_refusal, ArmRefusal::kNoLink);
  h.run(2);
  // The driver subscribes but its required topic has not published.
  h.link = linkWith(1, true, std::numeric_limits<double>::infinity());
  d = h.run(2);
  EXPECT_EQ(d.not_ready, ArmRefusal::kNoLink);
  EXPECT_EQ(d.link, LinkState::kNoDriverMessage);
  h.link = linkWith(1, true, 0.01);
  d = h.run(2);
  EXPECT_EQ(d.not_ready, ArmRefusal::kNone);
  h.armNow();
}

TEST(FlightSupervisor, LinkLostWhileArmedDescendsAndALinkThatReturnsGetsZero) {
  Harness h;
  h.link = linkWith(1, false, 0.0);
  h.armNow();
  h.sticks.thrust_pwm = 40000.0;
  SupervisorDecision d = h.run(150);  // past the post-arm slew
  ASSERT_EQ(d.mode, FlightMode::kArmed);
  EXPECT_NEAR(d.command.thrust_pwm, 40000.0, 1.0);

  h.link = linkWith(0, false, 0.0);  // crazyflie_server gone: nobody hears any thrust
  d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kFailsafe);
  EXPECT_EQ(d.cause, FailsafeCause::kLinkLost);
  EXPECT_TRUE(h.saw(SupervisorEvent::kFailsafeLinkLost));
  EXPECT_FALSE(d.rectify);
  EXPECT_EQ(d.command.thrust_pwm, 0.0);
  EXPECT_EQ(d.command.roll_rad, 0.0);
  const int calls = h.rectifier_calls;
  d = h.run(50);
  EXPECT_EQ(d.cause, FailsafeCause::kLinkLost);
  EXPECT_EQ(h.rectifier_calls, calls);
  // Arming is refused during it, whatever the sticks.
  h.sticks.thrust_pwm = 0.0;
  d = h.pressArm();
  EXPECT_EQ(d.arm_refusal, ArmRefusal::kInFailsafe);
  h.sticks.thrust_pwm = 40000.0;

  // The vehicle reconnects: the first step with the link sends zero, never the pilot's 40000.
  h.link = linkWith(1, false, 0.0);
  d = h.tick();
  expectMotorsOff(d, FlightMode::kDisarmed);
  EXPECT_TRUE(h.saw(SupervisorEvent::kLinkBack));
  d = h.run(100);
  expectMotorsOff(d, FlightMode::kDisarmed);
}

TEST(FlightSupervisor, LinkLostDescentEndsDisarmedAndOverridesOtherFailsafes) {
  Harness h;
  h.link = linkWith(1, false, 0.0);
  h.armNow();
  h.joystick_connected = false;  // joystick-lost hold first
  SupervisorDecision d = h.run(60);
  ASSERT_EQ(d.cause, FailsafeCause::kJoystickLost);
  h.link = linkWith(1, true, 0.6);  // the driver's topic goes stale
  d = h.tick();
  EXPECT_EQ(d.cause, FailsafeCause::kLinkLost);
  EXPECT_EQ(d.link, LinkState::kDriverMessageStale);
  // A driver that went quiet may still be heard: the descent thrust.
  EXPECT_EQ(d.command.thrust_pwm, h.supervisor().descentPwm());
  d = h.run(static_cast<int>(supervisorParams().descent_duration_s / kDt) + 2);
  EXPECT_EQ(d.mode, FlightMode::kDisarmed);
  EXPECT_TRUE(h.saw(SupervisorEvent::kDescentFinished));
}

// `joy` reports 0.0 for an axis until it moves, so a stick held at 60 %
// read as "low" and armed.
TEST(FlightSupervisor, ArmingNeedsTheThrustStickSeenAtItsBottom) {
  Harness h;
  h.raw_thrust_axis = true;
  h.thrust_axis = 0.0f;  // joy's made-up value; the stick is really at 60 %
  SupervisorDecision d = h.run(3);
  EXPECT_FALSE(d.thrust_stick_seen_low);
  EXPECT_EQ(d.not_ready, ArmRefusal::kThrustStickNotSeenLow);
  d = h.pressArm();
  EXPECT_EQ(d.mode, FlightMode::kDisarmed);
  EXPECT_EQ(d.arm_refusal, ArmRefusal::kThrustStickNotSeenLow);
  h.tick();
  // Near the bottom but not at it is still no evidence...
  h.thrust_axis = -0.85f;
  d = h.run(2);
  EXPECT_FALSE(d.thrust_stick_seen_low);
  // ... at the bottom is; back to rest (0.0, thrust 0) it may arm.
  h.thrust_axis = -1.0f;
  h.tick();
  h.thrust_axis = 0.0f;
  d = h.run(2);
  EXPECT_TRUE(d.thrust_stick_seen_low);
  EXPECT_EQ(d.not_ready, ArmRefusal::kNone);
  h.arm = true;
  d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kArmed);
  h.disarmNow();
  // The pad goes silent (joy reopening it) and comes back reporting 0.0: evidence gone.
  h.joystick_connected = false;
  h.run(static_cast<int>(supervisorParams().joy_timeout_s / kDt) + 5);
  h.joystick_connected = true;
  d = h.run(3);
  EXPECT_FALSE(d.thrust_stick_seen_low);
  h.arm = true;
  d = h.tick();
  EXPECT_EQ(d.arm_refusal, ArmRefusal::kThrustStickNotSeenLow);
}

TEST(FlightSupervisor, ThrustRampsAfterArmingAndDeadBandIsZero) {
  Harness h;
  h.armNow();
  const double rate = supervisorParams().arm_thrust_slew_pwm_per_s;
  const double hover = h.supervisor().hoverPwm();
  // The stick jumps long after arming: still a ramp (the slew ends at the first hover thrust).
  h.run(200);
  h.sticks.thrust_pwm = hover + 3000.0;
  double previous = 0.0;
  double t_reached = -1.0;
  const double t_jump = h.t;
  for (int i = 0; i < 120; ++i) {
    const SupervisorDecision d = h.tick();
    ASSERT_EQ(d.mode, FlightMode::kArmed);
    const double pwm = h.last_rectifier_input.thrust_pwm;
    // Up to the hover thrust it rises by rate·dt a step (the dead band holds the first
    // 1000 PWM at 0); the step that reaches hover ends the slew.
    if (previous < hover) {
      EXPECT_LE(pwm - previous, rate * kDt + kFirmwareThrustDeadbandPwm + 1e-6) << "step " << i;
    }
    EXPECT_TRUE(pwm == 0.0 || pwm >= kFirmwareThrustDeadbandPwm);
    if (pwm >= hover && t_reached < 0.0) t_reached = h.t - kDt - t_jump;
    previous = pwm;
  }
  EXPECT_NEAR(t_reached, hover / rate, 1.5 * kDt);
  EXPECT_NEAR(previous, hover + 3000.0, 1.0);
  // Past the hover thrust the slew is over: the pilot's thrust falls and rises at once.
  h.sticks.thrust_pwm = 20000.0;
  h.tick();
  EXPECT_NEAR(h.last_rectifier_input.thrust_pwm, 20000.0, 1.0);
  h.sticks.thrust_pwm = 50000.0;
  const SupervisorDecision d = h.tick();
  EXPECT_NEAR(d.command.thrust_pwm, 50000.0, 1.0);
  EXPECT_FALSE(d.thrust_slew_limited);
  // Below the firmware's dead band the command is exactly 0.
  h.sticks.thrust_pwm = 600.0;
  const SupervisorDecision low = h.tick();
  expectMotorsOff(low, FlightMode::kArmed);
  h.sticks.thrust_pwm = 1000.0;
  EXPECT_NEAR(h.tick().command.thrust_pwm, 1000.0, 1.0);
}

// A gamepad replugged with Start held (joystick_node reopening it reports the held button at
// once): the first message of the new session is a baseline, never a press.
TEST(FlightSupervisor, StartHeldThroughAReplugNeverArms) {
  Harness h;
  h.run(3);
  h.joystick_connected = false;  // unplugged
  h.run(static_cast<int>(supervisorParams().joy_timeout_s / kDt) + 5);
  h.arm = true;  // plugged in again with Start held
  h.joystick_connected = true;
  SupervisorDecision d = h.run(50);
  EXPECT_EQ(d.mode, FlightMode::kDisarmed);
  EXPECT_FALSE(h.saw(SupervisorEvent::kArmed));
  EXPECT_FALSE(h.saw(SupervisorEvent::kArmRefused));  // not even taken as a request
  // Released and pressed on the reconnected pad: a press.
  h.arm = false;
  h.tick();
  h.arm = true;
  d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kArmed);
  // A gap shorter than joy_timeout_s is the same session: its edges count.
  h.disarmNow();
  h.joystick_connected = false;
  h.run(static_cast<int>(0.5 * supervisorParams().joy_timeout_s / kDt));
  h.joystick_connected = true;
  h.arm = true;
  EXPECT_EQ(h.tick().mode, FlightMode::kArmed);
}

TEST(JudgeLink, ADriverStillConnectingIsNotALink) {
  LinkObservation l = linkWith(1, true, 0.01);  // rssi flowing, as during crazyflie_server's set-up
  l.ready_required = true;
  EXPECT_EQ(judgeLink(l, 0.5), LinkState::kDriverNotReady);
  EXPECT_FALSE(linkPresent(LinkState::kDriverNotReady));
  l.ready = true;
  EXPECT_EQ(judgeLink(l, 0.5), LinkState::kPresent);
  l.cmd_subscribers = 0;
  EXPECT_EQ(judgeLink(l, 0.5), LinkState::kNoSubscriber);
  l.cmd_subscribers = 1;
  l.message_age_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(judgeLink(l, 0.5), LinkState::kNoDriverMessage);
  l.checked = false;
  EXPECT_EQ(judgeLink(l, 0.5), LinkState::kNotChecked);
}

// crazyflie_server subscribes to cmd_vel and publishes rssi before its connection set-up ends,
// and forwards the last command it queued once it is ready: arming waits for the readiness
// probe, and a link-lost failsafe sends zero to a driver that is connecting, so the first
// thrust a new link forwards comes through the post-arm slew.
TEST(FlightSupervisor, ALinkBeingSetUpRefusesArmingAndGetsZero) {
  Harness h;
  h.link = linkWith(1, true, 0.01);
  h.link.ready_required = true;
  SupervisorDecision d = h.run(3);
  EXPECT_EQ(d.link, LinkState::kDriverNotReady);
  EXPECT_EQ(d.not_ready, ArmRefusal::kNoLink);
  d = h.pressArm();
  EXPECT_EQ(d.arm_refusal, ArmRefusal::kNoLink);
  h.tick();
  h.link.ready = true;  // the driver answered: it forwards from now on
  h.armNow();
  h.sticks.thrust_pwm = 40000.0;
  d = h.run(150);
  ASSERT_EQ(d.mode, FlightMode::kArmed);

  // The driver restarts: gone, then a new one subscribes and sets up its connection.
  for (const LinkState state :
       {LinkState::kNoSubscriber, LinkState::kDriverNotReady, LinkState::kNoDriverMessage}) {
    h.link = linkWith(
        state == LinkState::kNoSubscriber ? 0 : 1, true,
        state == LinkState::kNoDriverMessage ? std::numeric_limits<double>::infinity() : 0.01);
    h.link.ready_required = true;
    h.link.ready = state == LinkState::kNoDriverMessage;
    for (int i = 0; i < 20; ++i) {
      d = h.tick();
      ASSERT_EQ(d.mode, FlightMode::kFailsafe);
      ASSERT_EQ(d.link, state);
      EXPECT_EQ(d.command.thrust_pwm, 0.0) << toString(state);
    }
  }
  // Ready and publishing: DISARMED at once, zero; arming ramps from zero.
  h.link = linkWith(1, true, 0.01);
  h.link.ready_required = true;
  h.link.ready = true;
  d = h.tick();
  expectMotorsOff(d, FlightMode::kDisarmed);
  h.armNow();
  h.sticks.thrust_pwm = 40000.0;
  d = h.tick();
  EXPECT_TRUE(d.thrust_slew_limited);
  EXPECT_LE(d.command.thrust_pwm,
            supervisorParams().arm_thrust_slew_pwm_per_s * 2 * kDt + kFirmwareThrustDeadbandPwm);
}

TEST(FlightSupervisor, SeveralPublishersOrChangedParametersRefuseArming) {
  const auto refusal = [](const InputSources& sources) {
    Harness h;
    h.sources = sources;
    h.run(2);
    h.arm = true;
    return h.tick().arm_refusal;
  };
  InputSources s;
  EXPECT_EQ(refusal(s), ArmRefusal::kNone);
  s.joy_publishers = 2;
  EXPECT_EQ(refusal(s), ArmRefusal::kSeveralJoyPublishers);
  s.joy_publishers = 1;
  s.pose_publishers = 3;
  EXPECT_EQ(refusal(s), ArmRefusal::kSeveralPosePublishers);
  s.pose_publishers = 1;
  s.parameters_changed = true;
  EXPECT_EQ(refusal(s), ArmRefusal::kParametersChanged);
  // A second publisher appearing while ARMED is the node's to handle (it ignores the
  // newcomer): the supervisor keeps flying.
  Harness h;
  h.armNow();
  h.sources.pose_publishers = 2;
  h.sources.joy_publishers = 2;
  EXPECT_EQ(h.run(20).mode, FlightMode::kArmed);
}

TEST(FlightSupervisor, AStalledClockRefusesArmingAndEndsAFlightInADescent) {
  Harness h;
  h.sources.clock_stalled = true;
  h.run(2);
  h.arm = true;
  SupervisorDecision d = h.tick();
  EXPECT_EQ(d.arm_refusal, ArmRefusal::kClockStalled);
  h.arm = false;
  h.tick();
  h.sources.clock_stalled = false;
  h.flyArmed(100, 40000.0);
  h.sources.clock_stalled = true;  // the poses' age can no longer be judged
  d = h.tick();
  EXPECT_EQ(d.mode, FlightMode::kFailsafe);
  EXPECT_EQ(d.cause, FailsafeCause::kClockStalled);
  EXPECT_TRUE(h.saw(SupervisorEvent::kFailsafeClockStalled));
  EXPECT_FALSE(d.rectify);
  EXPECT_EQ(d.command.thrust_pwm, h.supervisor().descentPwm());
  EXPECT_EQ(d.command.pitch_rad, 0.0);
  EXPECT_NE(std::string(d.reason).find("ROS time"), std::string::npos);
  // The step clock runs on the steady clock meanwhile: the descent ends.
  d = h.run(static_cast<int>(supervisorParams().descent_duration_s / kDt) + 2);
  EXPECT_EQ(d.mode, FlightMode::kDisarmed);
  // From the joystick-lost hold too.
  h.sources.clock_stalled = false;
  h.armNow();
  h.joystick_connected = false;
  d = h.run(60);
  ASSERT_EQ(d.cause, FailsafeCause::kJoystickLost);
  h.sources.clock_stalled = true;
  EXPECT_EQ(h.tick().cause, FailsafeCause::kClockStalled);
}

}  // namespace
}  // namespace cbf_teleop
