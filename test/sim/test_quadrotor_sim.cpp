// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Tests of the lock-step Crazyflie simulator: rigid body of eq. (2)–(5), motors of eq. (13),
// the firmware-like attitude loop and command rules, floor and crashes, mocap, determinism.
#include "cbf_teleop/sim/quadrotor_sim.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/thrust_map.h"

// Counts heap allocations while g_count_allocations is set (see StepToDoesNotAllocate).
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

#if defined(__GNUC__) && !defined(__clang__)
// GCC does not see that the replaced operator delete below pairs with this operator new.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t size) {
  if (g_count_allocations.load()) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cbf_teleop {
namespace {

constexpr double kDeg = M_PI / 180.0;

double hoverPwm(const QuadrotorSimParams& p, double fraction_of_weight = 1.0) {
  return thrustToPwm(p.thrust_map, fraction_of_weight * p.mass_kg * p.gravity_mps2);
}

Eigen::Vector3d euler(const QuadrotorSim& sim) {
  return eulerZxyFromRotation(sim.state().orientation.toRotationMatrix());
}

CrazyflieCommand command(double thrust_pwm, double roll_rad = 0.0, double pitch_rad = 0.0,
                         double yaw_rate_radps = 0.0) {
  CrazyflieCommand c;
  c.roll_rad = roll_rad;
  c.pitch_rad = pitch_rad;
  c.yaw_rate_radps = yaw_rate_radps;
  c.thrust_pwm = thrust_pwm;
  return c;
}

// Sends `c` at 100 Hz on [t_from, t_to) and steps to t_to. Returns t_to.
double fly(QuadrotorSim* sim, const CrazyflieCommand& c, double t_from, double t_to) {
  for (int k = 0; t_from + 0.01 * k < t_to - 1e-9; ++k) sim->setCommand(c, t_from + 0.01 * k);
  sim->stepTo(t_to);
  return t_to;
}

// Hovering at `position` at t = 0: motors already at hover thrust, unlocked, hover PWM latched.
void startHovering(QuadrotorSim* sim, const Eigen::Vector3d& position,
                   double fraction_of_weight = 1.0) {
  const QuadrotorSimParams& p = sim->params();
  QuadrotorState s;
  s.position_m = position;
  s.motor_thrust_n.setConstant(p.mass_kg * p.gravity_mps2 / 4.0);
  sim->resetToState(s);
  sim->setCommand(command(0.0), 0.0);
  sim->setCommand(command(hoverPwm(p, fraction_of_weight)), 0.0);
}

QuadrotorSimParams quietParams() {
  QuadrotorSimParams p = crazyflie2SimParams();
  p.mocap_position_noise_std_m = 0.0;
  p.mocap_orientation_noise_std_rad = 0.0;
  return p;
}

TEST(QuadrotorSimParams, DefaultsAreValidAndEveryBrokenRuleIsNamed) {
  const QuadrotorSimParams good = crazyflie2SimParams();
  EXPECT_TRUE(good.validate().empty());
  EXPECT_TRUE(QuadrotorSim(good).valid());

  QuadrotorSimParams bad = good;
  bad.mass_kg = -1.0;
  bad.inertia_diag_kg_m2.z() = 1.0;  // breaks the triangle inequality
  bad.thrust_map.num_rotors = 6;
  bad.controller_rate_hz = 300.0;  // 3.33 ms is not a multiple of 1 ms
  bad.command_stop_timeout_s = 0.4;
  bad.mocap_latency_s = 1.0;  // does not fit the ring buffer at 100 Hz
  bad.obstacles.push_back(ObstacleBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(1.0, 0.0, 1.0)});
  const std::vector<std::string> errors = bad.validate();
  for (const char* field :
       {"mass_kg", "inertia_diag_kg_m2", "thrust_map.num_rotors", "controller_rate_hz",
        "command_stop_timeout_s", "mocap_latency_s", "obstacles[0]"}) {
    bool found = false;
    for (const std::string& e : errors) found = found || e.rfind(field, 0) == 0;
    EXPECT_TRUE(found) << field;
  }
  EXPECT_EQ(errors.size(), 7u);

  QuadrotorSim inert(bad);
  EXPECT_FALSE(inert.valid());
  inert.stepTo(1.0);
  EXPECT_EQ(inert.time(), 0.0);
}

TEST(QuadrotorSim, HoverPwmFromTheThrustMapHoldsAltitude) {
  QuadrotorSim sim(quietParams());
  startHovering(&sim, Eigen::Vector3d(0.0, 0.0, 1.0));
  fly(&sim, command(hoverPwm(sim.params())), 0.0, 5.0);
  EXPECT_NEAR(sim.state().position_m.z(), 1.0, 1e-3);
  EXPECT_LT(sim.state().velocity_mps.norm(), 1e-3);
  EXPECT_FALSE(sim.crash().crashed);
  EXPECT_TRUE(sim.state().motors_running);

  // 2 % above the hover PWM climbs: the test can tell thrust from weight.
  QuadrotorSim climb(quietParams());
  startHovering(&climb, Eigen::Vector3d(0.0, 0.0, 1.0));
  fly(&climb, command(1.02 * hoverPwm(climb.params())), 0.0, 1.0);
  EXPECT_GT(climb.state().position_m.z(), 1.05);
}

TEST(QuadrotorSim, PitchStepReaches63PercentInAbout015sAndAcceleratesAlongPlusX) {
  QuadrotorSim sim(quietParams());
  startHovering(&sim, Eigen::Vector3d(-1.5, 0.0, 1.5));
  const double target = 20.0 * kDeg;
  const CrazyflieCommand c = command(hoverPwm(sim.params()), 0.0, target);
  double t63 = -1.0, peak = 0.0;
  for (int k = 1; k <= 800; ++k) {
    const double t = 0.001 * k;
    if (k % 10 == 1) sim.setCommand(c, t - 0.001);
    sim.stepTo(t);
    const double pitch = euler(sim).y();
    if (t63 < 0.0 && pitch >= (1.0 - std::exp(-1.0)) * target) t63 = t;
    peak = std::max(peak, pitch);
  }
  EXPECT_GE(t63, 0.10);
  EXPECT_LE(t63, 0.22);
  EXPECT_LT(peak, 1.15 * target);  // no large overshoot
  EXPECT_NEAR(euler(sim).y(), target, 1.5 * kDeg);
  EXPECT_NEAR(euler(sim).x(), 0.0, 0.2 * kDeg);
  EXPECT_GT(sim.state().velocity_mps.x(), 1.0);
  EXPECT_NEAR(sim.state().velocity_mps.y(), 0.0, 0.01);
  EXPECT_FALSE(sim.crash().crashed);
}

TEST(QuadrotorSim, PositiveRollAcceleratesAlongMinusY) {
  QuadrotorSim sim(quietParams());
  startHovering(&sim, Eigen::Vector3d(0.0, 1.0, 1.5));
  fly(&sim, command(hoverPwm(sim.params()), 10.0 * kDeg), 0.0, 0.6);
  EXPECT_NEAR(euler(sim).x(), 10.0 * kDeg, 1.5 * kDeg);
  EXPECT_LT(sim.state().velocity_mps.y(), -0.3);
  EXPECT_NEAR(sim.state().velocity_mps.x(), 0.0, 0.01);
}

TEST(QuadrotorSim, PositiveYawRateTurnsCounterClockwise) {
  QuadrotorSim sim(quietParams());
  startHovering(&sim, Eigen::Vector3d(0.0, 0.0, 1.5));
  fly(&sim, command(hoverPwm(sim.params()), 0.0, 0.0, 1.0), 0.0, 1.0);
  EXPECT_NEAR(sim.state().body_rate_radps.z(), 1.0, 0.1);
  const double yaw = euler(sim).z();
  EXPECT_GT(yaw, 0.6);
  EXPECT_LT(yaw, 1.0);
  // Body x turned from +x towards +y.
  EXPECT_GT(sim.state().orientation.toRotationMatrix()(1, 0), 0.5);
}

TEST(QuadrotorSim, TorqueFreeRotationConservesAngularMomentumAndEnergy) {
  QuadrotorSimParams p = quietParams();
  p.gravity_mps2 = 0.0;
  QuadrotorSim sim(p);
  QuadrotorState s;
  s.position_m = Eigen::Vector3d(0.0, 0.0, 1.5);
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  s.body_rate_radps = Eigen::Vector3d(8.0, 3.0, 10.0);  // not about a principal axis
  sim.resetToState(s);                                  // thrust locked: motors off, M = 0

  const Eigen::Vector3d j = p.inertia_diag_kg_m2;
  auto momentumWorld = [&] {
    return Eigen::Vector3d(sim.state().orientation.toRotationMatrix() *
                           j.cwiseProduct(sim.state().body_rate_radps));
  };
  auto energy = [&] {
    const Eigen::Vector3d& w = sim.state().body_rate_radps;
    return 0.5 * w.dot(j.cwiseProduct(w));
  };
  const Eigen::Vector3d l0 = momentumWorld();
  const double e0 = energy();
  double max_body_rate_change = 0.0;
  for (int k = 1; k <= 200; ++k) {
    sim.stepTo(0.01 * k);
    EXPECT_LT((momentumWorld() - l0).norm(), 1e-6 * l0.norm()) << "t = " << 0.01 * k;
    EXPECT_NEAR(energy(), e0, 1e-6 * e0);
    max_body_rate_change =
        std::max(max_body_rate_change, (sim.state().body_rate_radps - s.body_rate_radps).norm());
  }
  // The gyroscopic term Ω × JΩ of eq. (5) makes the body rates precess (for this nearly
  // axisymmetric body at (J_z − J_x)/J_x·Ω_z ≈ 7.6 rad/s); without it they would stay constant.
  EXPECT_GT(max_body_rate_change, 5.0);
  EXPECT_NEAR(sim.state().body_rate_radps.z(), s.body_rate_radps.z(), 0.1);  // J_x ≈ J_y
  EXPECT_NEAR(sim.state().position_m.z(), 1.5, 1e-12);
  EXPECT_NEAR(sim.state().orientation.norm(), 1.0, 1e-12);
}

TEST(QuadrotorSim, ThrustLockIgnoresCommandsUntilAZeroThrustCommand) {
  const QuadrotorSimParams p = quietParams();
  QuadrotorSim sim(p);
  sim.reset(Eigen::Vector3d::Zero(), 0.0);
  double t = fly(&sim, command(50000.0), 0.0, 1.0);
  EXPECT_TRUE(sim.state().thrust_locked);
  EXPECT_FALSE(sim.state().motors_running);
  EXPECT_EQ(sim.state().position_m.z(), 0.0);

  // Below the deadband counts as zero and releases the lock, without spinning the motors.
  sim.setCommand(command(0.5 * p.thrust_deadband_pwm), t);
  t = fly(&sim, command(0.5 * p.thrust_deadband_pwm), t, t + 0.1);
  EXPECT_FALSE(sim.state().thrust_locked);
  EXPECT_FALSE(sim.state().motors_running);
  EXPECT_EQ(sim.state().setpoint.thrust_pwm, 0.0);

  t = fly(&sim, command(50000.0), t, t + 1.0);
  EXPECT_TRUE(sim.state().motors_running);
  EXPECT_GT(sim.state().position_m.z(), 0.3);
}

TEST(QuadrotorSim, CommandTimeoutLevelsOutAfterHalfASecondAndStopsMotorsAfterTwo) {
  QuadrotorSimParams p = quietParams();
  p.room_min_m = Eigen::Vector3d(-50.0, -50.0, 0.0);
  p.room_max_m = Eigen::Vector3d(50.0, 50.0, 10.0);
  QuadrotorSim sim(p);
  startHovering(&sim, Eigen::Vector3d(0.0, 0.0, 5.0));
  const double hover = hoverPwm(p);
  fly(&sim, command(hover, 10.0 * kDeg), 0.0, 0.5);
  const double t_last = 0.5;
  sim.setCommand(command(hover, 10.0 * kDeg), t_last);  // the last command

  sim.stepTo(t_last + 0.45);
  EXPECT_FALSE(sim.state().levelled_out);
  EXPECT_NEAR(euler(sim).x(), 10.0 * kDeg, 1.5 * kDeg);

  sim.stepTo(t_last + 0.55);
  EXPECT_TRUE(sim.state().levelled_out);
  EXPECT_EQ(sim.state().setpoint.roll_rad, 0.0);
  EXPECT_EQ(sim.state().setpoint.thrust_pwm, hover);  // thrust kept

  sim.stepTo(t_last + 1.5);
  EXPECT_NEAR(euler(sim).x(), 0.0, 1.0 * kDeg);
  EXPECT_NEAR(sim.state().velocity_mps.z(), 0.0, 0.15);  // still carrying its weight

  sim.stepTo(t_last + 1.95);
  EXPECT_FALSE(sim.state().stopped);
  EXPECT_TRUE(sim.state().motors_running);

  sim.stepTo(t_last + 2.05);
  EXPECT_TRUE(sim.state().stopped);
  EXPECT_FALSE(sim.state().motors_running);
  EXPECT_EQ(sim.state().motor_pwm.maxCoeff(), 0.0);
  sim.stepTo(t_last + 2.3);
  EXPECT_LT(sim.state().motor_thrust_n.sum(), 0.01 * p.mass_kg * p.gravity_mps2);
  EXPECT_LT(sim.state().velocity_mps.z(), -0.5);  // falling

  // A new command resumes flight; the thrust lock does not re-engage.
  sim.setCommand(command(hover), t_last + 2.3);
  sim.stepTo(t_last + 2.32);
  EXPECT_FALSE(sim.state().stopped);
  EXPECT_TRUE(sim.state().motors_running);
}

TEST(QuadrotorSim, RestsOnTheFloorBelowWeightAndTakesOffAbove) {
  const QuadrotorSimParams p = quietParams();
  QuadrotorSim sim(p);
  sim.reset(Eigen::Vector3d(0.5, -0.5, 0.0), 0.3);
  double t = fly(&sim, command(0.0), 0.0, 0.1);
  for (int i = 0; i < 30; ++i) {
    t = fly(&sim, command(0.9 * hoverPwm(p), 5.0 * kDeg, 0.0, 0.5), t, t + 0.1);
    ASSERT_EQ(sim.state().position_m.z(), 0.0);
    ASSERT_EQ(sim.state().velocity_mps.norm(), 0.0);
    ASSERT_TRUE(sim.state().on_floor);
  }
  EXPECT_TRUE(sim.state().motors_running);
  EXPECT_EQ(sim.state().position_m.x(), 0.5);
  EXPECT_NEAR(euler(sim).z(), 0.3, 1e-12);
  EXPECT_FALSE(sim.crash().crashed);

  t = fly(&sim, command(1.1 * hoverPwm(p)), t, t + 1.0);
  EXPECT_GT(sim.state().position_m.z(), 0.2);
  EXPECT_FALSE(sim.state().on_floor);
  EXPECT_FALSE(sim.crash().crashed);
}

TEST(QuadrotorSim, HardLandingIsACrashGentleLandingIsNot) {
  const QuadrotorSimParams p = quietParams();
  {
    QuadrotorSim sim(p);
    sim.reset(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);  // motors off: falls 1 m
    sim.stepTo(1.0);
    ASSERT_TRUE(sim.crash().crashed);
    EXPECT_EQ(sim.crash().reason, CrashReason::kFloorImpactSpeed);
    EXPECT_NEAR(sim.crash().speed_mps, std::sqrt(2.0 * p.gravity_mps2 * 1.0), 0.02);
    EXPECT_NEAR(sim.crash().time_s, std::sqrt(2.0 / p.gravity_mps2), 0.002);
    EXPECT_EQ(sim.crash().position_m.z(), 0.0);
    EXPECT_EQ(sim.state().position_m.z(), 0.0);
    EXPECT_STREQ(crashReasonName(sim.crash().reason), "floor impact too fast");
  }
  {
    QuadrotorSim sim(p);
    startHovering(&sim, Eigen::Vector3d(0.0, 0.0, 0.3), 0.98);
    fly(&sim, command(hoverPwm(p, 0.98)), 0.0, 3.0);  // a ≈ −0.2 m/s²: touches at ≈ 0.34 m/s
    EXPECT_FALSE(sim.crash().crashed);
    EXPECT_TRUE(sim.state().on_floor);
    EXPECT_EQ(sim.state().position_m.z(), 0.0);
  }
  {
    QuadrotorSim sim(p);
    QuadrotorState s;
    s.position_m = Eigen::Vector3d(0.0, 0.0, 0.005);  // slow touchdown (0.3 m/s) …
    s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(60.0 * kDeg, Eigen::Vector3d::UnitX()));
    sim.resetToState(s);
    sim.stepTo(0.5);
    ASSERT_TRUE(sim.crash().crashed);  // … but on its side
    EXPECT_EQ(sim.crash().reason, CrashReason::kFloorImpactTilt);
    EXPECT_LT(sim.crash().speed_mps, p.floor_crash_speed_mps);
  }
}

TEST(QuadrotorSim, WallCeilingAndObstacleCrashesAreReportedWithSpeedAndFreeze) {
  QuadrotorSimParams p = quietParams();
  {
    QuadrotorSim sim(p);
    startHovering(&sim, Eigen::Vector3d(1.8, 0.0, 1.0));
    fly(&sim, command(hoverPwm(p), 0.0, 20.0 * kDeg), 0.0, 3.0);
    ASSERT_TRUE(sim.crash().crashed);
    EXPECT_EQ(sim.crash().reason, CrashReason::kWall);
    EXPECT_NEAR(sim.crash().position_m.x(), p.room_max_m.x() - p.collision_radius_m, 0.01);
    EXPECT_GT(sim.crash().velocity_mps.x(), 0.5);
    EXPECT_NEAR(sim.crash().speed_mps, sim.crash().velocity_mps.norm(), 1e-12);
    EXPECT_GT(sim.crash().time_s, 0.3);
    // Frozen: motors off, no motion, stays crashed even with new commands.
    const Eigen::Vector3d where = sim.state().position_m;
    fly(&sim, command(hoverPwm(p)), 3.0, 4.0);
    EXPECT_EQ(sim.state().position_m, where);
    EXPECT_FALSE(sim.state().motors_running);
    EXPECT_EQ(sim.state().motor_thrust_n.sum(), 0.0);
    EXPECT_TRUE(sim.state().crashed);
  }
  {
    QuadrotorSim sim(p);
    startHovering(&sim, Eigen::Vector3d(0.0, 0.0, 2.5));
    fly(&sim, command(1.3 * hoverPwm(p)), 0.0, 2.0);
    ASSERT_TRUE(sim.crash().crashed);
    EXPECT_EQ(sim.crash().reason, CrashReason::kCeiling);
    EXPECT_GT(sim.crash().speed_mps, 0.3);
  }
  {
    p.obstacles.push_back(ObstacleBox{Eigen::Vector3d(-1.0, 1.0, 0.5), Eigen::Vector3d::Ones()});
    p.obstacles.push_back(
        ObstacleBox{Eigen::Vector3d(1.0, 0.0, 0.5), Eigen::Vector3d(0.2, 0.2, 0.5)});
    QuadrotorSim sim(p);
    startHovering(&sim, Eigen::Vector3d(0.3, 0.0, 0.6));
    fly(&sim, command(hoverPwm(p), 0.0, 15.0 * kDeg), 0.0, 2.0);
    ASSERT_TRUE(sim.crash().crashed);
    EXPECT_EQ(sim.crash().reason, CrashReason::kObstacle);
    EXPECT_EQ(sim.crash().obstacle_index, 1);
    EXPECT_NEAR(sim.crash().position_m.x(), 0.8 - p.collision_radius_m, 0.01);
    EXPECT_GT(sim.crash().speed_mps, 0.3);
  }
}

TEST(QuadrotorSim, MocapIsSampledAtItsRateAndDeliveredAfterTheLatency) {
  struct Case {
    double rate_hz, latency_s;
  };
  for (const Case& c : {Case{100.0, 0.010}, Case{200.0, 0.025}}) {
    QuadrotorSimParams p = quietParams();
    p.mocap_rate_hz = c.rate_hz;
    p.mocap_latency_s = c.latency_s;
    QuadrotorSim sim(p);
    startHovering(&sim, Eigen::Vector3d(-1.0, 0.0, 1.0));
    std::vector<Eigen::Vector3d> truth{sim.state().position_m};  // one per ms
    std::vector<MocapSample> got;
    std::vector<double> popped_at;
    const CrazyflieCommand cmd = command(hoverPwm(p), 5.0 * kDeg, 10.0 * kDeg);
    for (int k = 1; k <= 1000; ++k) {
      const double t = 0.001 * k;
      if (k % 10 == 0) sim.setCommand(cmd, t);
      sim.stepTo(t);
      truth.push_back(sim.state().position_m);
      MocapSample m;
      while (sim.popMocap(t, &m)) {
        got.push_back(m);
        popped_at.push_back(t);
      }
    }
    // Samples at 0, 1/rate, … delivered by t = 1 s: those taken up to 1 s − latency.
    const int expected = static_cast<int>(std::floor((1.0 - c.latency_s) * c.rate_hz + 1e-6)) + 1;
    ASSERT_EQ(static_cast<int>(got.size()), expected);
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_NEAR(got[i].sample_time_s, i / c.rate_hz, 1e-9);
      EXPECT_NEAR(got[i].delivery_time_s - got[i].sample_time_s, c.latency_s, 1e-12);
      EXPECT_NEAR(popped_at[i], got[i].delivery_time_s, 1e-9);  // not earlier, not later
      const auto ms = static_cast<std::size_t>(std::lround(got[i].sample_time_s * 1000.0));
      EXPECT_EQ(got[i].position_m, truth[ms]);  // the state from `latency` ago, exactly
    }
    // The vehicle moved during the latency, so the delivered pose is old.
    const auto last_ms = static_cast<std::size_t>(std::lround(popped_at.back() * 1000.0));
    EXPECT_GT((got.back().position_m - truth[last_ms]).norm(), 1e-4);
  }
}

TEST(QuadrotorSim, MocapNoiseHasTheConfiguredStandardDeviation) {
  QuadrotorSimParams p = crazyflie2SimParams();
  p.mocap_rate_hz = 1000.0;
  p.mocap_position_noise_std_m = 0.001;
  p.mocap_orientation_noise_std_rad = 0.004;
  QuadrotorSim sim(p);
  sim.reset(Eigen::Vector3d(0.2, 0.3, 0.0), 0.7);  // at rest on the floor: truth is constant
  const Eigen::Vector3d r = sim.state().position_m;
  const Eigen::Quaterniond q = sim.state().orientation;
  Eigen::Vector3d sum_p = Eigen::Vector3d::Zero(), sum_p2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_o2 = Eigen::Vector3d::Zero();
  int n = 0;
  for (int k = 1; k <= 4000; ++k) {
    sim.stepTo(0.001 * k);
    MocapSample m;
    while (sim.popMocap(0.001 * k, &m)) {
      const Eigen::Vector3d dp = m.position_m - r;
      const Eigen::AngleAxisd da(q.conjugate() * m.orientation);
      const Eigen::Vector3d dr = da.angle() * da.axis();
      sum_p += dp;
      sum_p2 += dp.cwiseProduct(dp);
      sum_o2 += dr.cwiseProduct(dr);
      ++n;
    }
  }
  ASSERT_GT(n, 3900);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sum_p[i] / n, 0.0, 0.1 * p.mocap_position_noise_std_m);
    EXPECT_NEAR(std::sqrt(sum_p2[i] / n), p.mocap_position_noise_std_m,
                0.2 * p.mocap_position_noise_std_m);
    EXPECT_NEAR(std::sqrt(sum_o2[i] / n), p.mocap_orientation_noise_std_rad,
                0.2 * p.mocap_orientation_noise_std_rad);
  }
  EXPECT_EQ(sim.droppedMocapSamples(), 0u);
}

TEST(QuadrotorSim, WindIsASeededOrnsteinUhlenbeckForceAboutItsMean) {
  QuadrotorSimParams p = quietParams();
  p.wind_enabled = true;
  p.wind_mean_force_n = Eigen::Vector3d(0.01, 0.0, 0.0);
  p.wind_gust_std_n = 0.0;
  {
    QuadrotorSim sim(p);
    startHovering(&sim, Eigen::Vector3d(0.0, 0.0, 1.0));
    fly(&sim, command(hoverPwm(p)), 0.0, 1.0);
    EXPECT_NEAR(sim.state().velocity_mps.x(), 0.01 / p.mass_kg * 1.0, 0.02);
  }
  p.wind_gust_std_n = 0.005;
  p.wind_correlation_time_s = 0.02;
  QuadrotorSim sim(p);
  sim.reset(Eigen::Vector3d::Zero(), 0.0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  const int n = 2000;
  for (int k = 1; k <= n; ++k) {
    sim.stepTo(0.1 * k);  // 5 correlation times apart
    const Eigen::Vector3d g = sim.state().wind_force_n - p.wind_mean_force_n;
    sum += g;
    sum2 += g.cwiseProduct(g);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sum[i] / n, 0.0, 0.1 * p.wind_gust_std_n);
    EXPECT_NEAR(std::sqrt(sum2[i] / n), p.wind_gust_std_n, 0.2 * p.wind_gust_std_n);
  }
}

// A 3 s flight with wind and mocap noise; returns the final state and every mocap sample.
struct RecordedRun {
  QuadrotorState final_state;
  std::vector<MocapSample> mocap;
};

RecordedRun scriptedRun(std::uint64_t seed) {
  QuadrotorSimParams p = crazyflie2SimParams();
  p.seed = seed;
  p.wind_enabled = true;
  p.wind_gust_std_n = 0.01;
  p.wind_correlation_time_s = 0.5;
  QuadrotorSim sim(p);
  sim.reset(Eigen::Vector3d(0.0, 0.0, 0.0), 0.0);
  RecordedRun run;
  for (int k = 0; k < 300; ++k) {
    const double t = 0.01 * k;
    const double thrust = k == 0 ? 0.0 : (k < 50 ? 1.08 : 1.0) * hoverPwm(p);
    sim.setCommand(command(thrust, 0.1 * std::sin(3.0 * t), 0.1 * std::cos(2.0 * t), 0.2), t);
    MocapSample m;
    while (sim.popMocap(t, &m)) run.mocap.push_back(m);
  }
  sim.stepTo(3.0);
  run.final_state = sim.state();
  return run;
}

TEST(QuadrotorSim, SameSeedIsBitIdenticalDifferentSeedsDiffer) {
  const RecordedRun a = scriptedRun(7), b = scriptedRun(7), c = scriptedRun(8);
  ASSERT_EQ(a.mocap.size(), b.mocap.size());
  ASSERT_GT(a.mocap.size(), 250u);
  for (std::size_t i = 0; i < a.mocap.size(); ++i) {
    EXPECT_EQ(a.mocap[i].position_m, b.mocap[i].position_m);
    EXPECT_EQ(a.mocap[i].orientation.coeffs(), b.mocap[i].orientation.coeffs());
  }
  EXPECT_EQ(a.final_state.position_m, b.final_state.position_m);
  EXPECT_EQ(a.final_state.velocity_mps, b.final_state.velocity_mps);
  EXPECT_EQ(a.final_state.orientation.coeffs(), b.final_state.orientation.coeffs());
  EXPECT_EQ(a.final_state.body_rate_radps, b.final_state.body_rate_radps);
  EXPECT_EQ(a.final_state.motor_thrust_n, b.final_state.motor_thrust_n);
  EXPECT_FALSE(a.final_state.crashed);
  EXPECT_GT(a.final_state.position_m.z(), 0.3);  // it really flew

  EXPECT_NE(a.final_state.position_m, c.final_state.position_m);
  EXPECT_NE(a.mocap[1].position_m, c.mocap[1].position_m);
}

TEST(QuadrotorSim, StepToAndPopMocapDoNotAllocate) {
  QuadrotorSimParams p = crazyflie2SimParams();
  p.wind_enabled = true;
  p.wind_gust_std_n = 0.01;
  p.obstacles.push_back(ObstacleBox{Eigen::Vector3d(2.0, 2.0, 0.5), Eigen::Vector3d::Ones()});
  QuadrotorSim sim(p);
  startHovering(&sim, Eigen::Vector3d(0.0, 0.0, 1.0));
  g_allocations = 0;
  g_count_allocations = true;
  MocapSample m;
  for (int k = 1; k <= 100; ++k) {
    sim.setCommand(command(hoverPwm(p), 0.05, 0.0, 0.1), 0.01 * k);
    while (sim.popMocap(0.01 * k, &m)) {
    }
  }
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_NEAR(sim.time(), 1.0, 1e-9);
}

}  // namespace
}  // namespace cbf_teleop
