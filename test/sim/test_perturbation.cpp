// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Perturbations of the lock-step closed loop (core/perturbation.h) and the simulator features
// they use: GIVEN a perturbation WHEN it is drawn, validated and applied THEN the simulated
// vehicle, mocap and radio really differ by that much (attitude step response, trim drift, lost
// poses, late commands), and the nominal perturbation changes nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/sim/perturbation.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

constexpr double kDeg = M_PI / 180.0;

bool hasError(const std::vector<std::string>& errors, const std::string& key) {
  for (const std::string& e : errors) {
    if (e.rfind(key + ":", 0) == 0) return true;
  }
  return false;
}

ClosedLoopConfig nominalFlight(const std::string& scenario, PilotProfile profile,
                               std::uint64_t seed) {
  ClosedLoopConfig c;
  c.sim = crazyflie2SimParams();
  c.sim.seed = seed;
  c.rectifier = test::crazyflieRectifier(AttitudeModel::kExact, true);
  c.barriers = test::scenarioBarriers(scenario);
  c.estimator = test::estimatorParams();
  c.latency_compensation_s = test::kLatencyCompensation_s;
  c.supervisor = test::supervisorParams();
  c.joystick = xbox360Mapping();
  PilotSceneKind kind = PilotSceneKind::kBox;
  parsePilotSceneKind(scenario, &kind);
  c.pilot = crazyfliePilotParams(profile, paperPilotScene(kind), seed);
  c.duration_s = 20.0;
  return c;
}

TEST(Perturbation, DefaultIsValidAndBadFieldsAreNamed) {
  EXPECT_TRUE(Perturbation().validate().empty());
  Perturbation p;
  p.mocap_latency_s = -0.001;
  p.mocap_rate_hz = 5.0;
  p.pose_dropout_fraction = 0.6;
  p.radio_latency_s = std::nan("");
  p.latency_config_error_s = 0.2;
  p.mass_scale = 2.0;
  p.thrust_scale = 0.0;
  p.motor_lag_scale = 5.0;
  p.attitude_time_scale = 0.1;
  p.trim_rad = Eigen::Vector2d(0.0, 10.0 * kDeg);
  p.wind_mps2 = Eigen::Vector2d(3.0, 0.0);
  p.mocap_noise_m = -1.0;
  const std::vector<std::string> errors = p.validate();
  EXPECT_EQ(errors.size(), 12u);
  for (const char* key :
       {"mocap_latency_s", "mocap_rate_hz", "pose_dropout_fraction", "radio_latency_s",
        "latency_config_error_s", "mass_scale", "thrust_scale", "motor_lag_scale",
        "attitude_time_scale", "trim_rad", "wind_mps2", "mocap_noise_m"}) {
    EXPECT_TRUE(hasError(errors, key)) << key;
  }
}

// GIVEN 4000 draws from the safety envelope's ranges THEN each is valid, applies to a valid
// simulator, lies in its range and fills it; the same seed gives the same draw.
TEST(Perturbation, DrawsFillTheSafetyEnvelopeAndRepeat) {
  const PerturbationRanges r = safetyEnvelopeRanges();
  double lat_max = 0, rate_min = 1e9, rate_max = 0, drop_max = 0, radio_max = 0, err_min = 0,
         err_max = 0, mass_min = 9, mass_max = 0, lag_min = 9, lag_max = 0, att_min = 9,
         att_max = 0, trim_max = 0, wind_max = 0, noise_max = 0;
  int invalid = 0, inside = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const Perturbation p = drawPerturbation(1000 + i, r);
    ClosedLoopConfig c = nominalFlight("box", PilotProfile::kNovice, 1);
    applyPerturbation(p, &c);
    if (!p.validate().empty() || !c.sim.validate().empty()) ++invalid;
    inside += insideTargetEnvelope(p) ? 1 : 0;
    lat_max = std::max(lat_max, p.mocap_latency_s);
    rate_min = std::min(rate_min, p.mocap_rate_hz);
    rate_max = std::max(rate_max, p.mocap_rate_hz);
    drop_max = std::max(drop_max, p.pose_dropout_fraction);
    radio_max = std::max(radio_max, p.radio_latency_s);
    err_min = std::min(err_min, p.latency_config_error_s);
    err_max = std::max(err_max, p.latency_config_error_s);
    mass_min = std::min({mass_min, p.mass_scale, p.thrust_scale});
    mass_max = std::max({mass_max, p.mass_scale, p.thrust_scale});
    lag_min = std::min(lag_min, p.motor_lag_scale);
    lag_max = std::max(lag_max, p.motor_lag_scale);
    att_min = std::min(att_min, p.attitude_time_scale);
    att_max = std::max(att_max, p.attitude_time_scale);
    trim_max = std::max(trim_max, p.trim_rad.cwiseAbs().maxCoeff());
    wind_max = std::max(wind_max, p.wind_mps2.norm());
    noise_max = std::max(noise_max, p.mocap_noise_m);
  }
  EXPECT_EQ(invalid, 0);
  EXPECT_NEAR(lat_max, 0.060, 0.001);
  EXPECT_DOUBLE_EQ(rate_min, 50.0);
  EXPECT_DOUBLE_EQ(rate_max, 1000.0 / 3.0);
  EXPECT_NEAR(drop_max, 0.20, 0.002);
  EXPECT_NEAR(radio_max, 0.020, 0.0005);
  EXPECT_NEAR(err_min, -0.010, 0.0005);
  EXPECT_NEAR(err_max, 0.010, 0.0005);
  EXPECT_NEAR(mass_min, 0.85, 0.002);
  EXPECT_NEAR(mass_max, 1.15, 0.002);
  EXPECT_NEAR(lag_min, 0.5, 0.01);
  EXPECT_NEAR(lag_max, 2.0, 0.02);
  EXPECT_NEAR(att_min, 0.7, 0.002);
  EXPECT_NEAR(att_max, 1.3, 0.002);
  EXPECT_NEAR(trim_max, 2.0 * kDeg, 0.01 * kDeg);
  EXPECT_NEAR(wind_max, 0.5, 0.005);
  EXPECT_NEAR(noise_max, 0.005, 0.0001);
  // Latency ≤ 30 ms is half the draws and wind ≤ 0.3 m/s² 60 %: about 30 % are in the target.
  EXPECT_NEAR(static_cast<double>(inside) / n, 0.30, 0.03);
  EXPECT_EQ(drawPerturbation(7, r).format(), drawPerturbation(7, r).format());
  EXPECT_NE(drawPerturbation(7, r).format(), drawPerturbation(8, r).format());
}

// GIVEN 2000 draws from the target's ranges THEN every one is inside the target, and the draws
// reach its corners (30 ms of mocap latency, 0.3 m/s² of wind, ±10 ms configured, ±15 %, ×2, ±30 %,
// ±2°); a field just past any bound of the target is outside it.
TEST(Perturbation, TargetRangesDrawOnlyInsideTheTargetAndFillIt) {
  const PerturbationRanges r = targetEnvelopeRanges();
  double lat_max = 0, wind_max = 0, err_max = 0, mass_max = 0, lag_max = 0, att_max = 0,
         trim_max = 0;
  int outside = 0;
  for (int i = 0; i < 2000; ++i) {
    const Perturbation p = drawPerturbation(5000 + i, r);
    outside += insideTargetEnvelope(p) ? 0 : 1;
    lat_max = std::max(lat_max, p.mocap_latency_s);
    wind_max = std::max(wind_max, p.wind_mps2.norm());
    err_max = std::max(err_max, std::fabs(p.latency_config_error_s));
    mass_max = std::max({mass_max, std::fabs(p.mass_scale - 1.0), std::fabs(p.thrust_scale - 1.0)});
    lag_max = std::max({lag_max, p.motor_lag_scale, 1.0 / p.motor_lag_scale});
    att_max = std::max(att_max, std::fabs(p.attitude_time_scale - 1.0));
    trim_max = std::max(trim_max, p.trim_rad.cwiseAbs().maxCoeff());
  }
  EXPECT_EQ(outside, 0);
  EXPECT_NEAR(lat_max, 0.030, 0.0005);
  EXPECT_NEAR(wind_max, 0.3, 0.005);
  EXPECT_NEAR(err_max, 0.010, 0.0005);
  EXPECT_NEAR(mass_max, 0.15, 0.002);
  EXPECT_NEAR(lag_max, 2.0, 0.02);
  EXPECT_NEAR(att_max, 0.3, 0.003);
  EXPECT_NEAR(trim_max, 2.0 * kDeg, 0.02 * kDeg);

  const Perturbation nominal;
  EXPECT_TRUE(insideTargetEnvelope(nominal));
  const std::vector<void (*)(Perturbation*)> past = {
      [](Perturbation* p) { p->mocap_latency_s = 0.0301; },
      [](Perturbation* p) { p->mocap_rate_hz = 49.0; },
      [](Perturbation* p) { p->mocap_rate_hz = 334.0; },
      [](Perturbation* p) { p->pose_dropout_fraction = 0.201; },
      [](Perturbation* p) { p->radio_latency_s = 0.0201; },
      [](Perturbation* p) { p->latency_config_error_s = -0.0101; },
      [](Perturbation* p) { p->mass_scale = 0.849; },
      [](Perturbation* p) { p->thrust_scale = 1.151; },
      [](Perturbation* p) { p->motor_lag_scale = 0.49; },
      [](Perturbation* p) { p->motor_lag_scale = 2.01; },
      [](Perturbation* p) { p->attitude_time_scale = 1.301; },
      [](Perturbation* p) { p->trim_rad.y() = -2.01 * kDeg; },
      [](Perturbation* p) { p->wind_mps2 = Eigen::Vector2d(0.25, 0.17); },
      [](Perturbation* p) { p->mocap_noise_m = 0.0051; },
  };
  PerturbationRanges wide = safetyEnvelopeRanges();  // Every bound widened.
  wide.mocap_rate_min_hz = 20.0;
  wide.mocap_rate_max_hz = 1000.0;
  wide.motor_lag_scale_max = 4.0;
  wide.mocap_noise_max_m = 0.02;
  wide.pose_dropout_max = 0.5;
  wide.radio_latency_max_s = 0.1;
  wide.attitude_time_error_max = 1.0;
  wide.mass_error_max = 0.5;
  wide.thrust_error_max = 0.5;
  wide.latency_config_error_max_s = 0.05;
  wide.trim_max_rad = 5.0 * kDeg;
  for (std::size_t i = 0; i < past.size(); ++i) {
    Perturbation p;
    past[i](&p);
    EXPECT_FALSE(insideTargetEnvelope(p)) << "bound " << i << ": " << p.format();
    EXPECT_TRUE(withinRanges(p, wide)) << "bound " << i;
  }
}

// The nominal perturbation applied to the nominal flight changes nothing: bit-identical.
TEST(Perturbation, NominalChangesNothing) {
  for (PilotProfile profile : {PilotProfile::kBangBang, PilotProfile::kNovice}) {
    const ClosedLoopConfig plain = nominalFlight("tube", profile, 3);
    ClosedLoopConfig perturbed = plain;
    applyPerturbation(Perturbation(), &perturbed);
    const FlightSummary a = runClosedLoop(plain), b = runClosedLoop(perturbed);
    EXPECT_EQ(a.deepest_violation_m, b.deepest_violation_m) << toString(profile);
    EXPECT_EQ(a.overridden_steps, b.overridden_steps) << toString(profile);
    EXPECT_GT(a.airborne_s, 10.0) << toString(profile);
  }
}

/// 63 % time of a 20° roll step from hover, in flight, with the attitude loop scaled by s.
double rollStepRiseTime(double time_scale) {
  QuadrotorSimParams p = crazyflie2SimParams();
  p.attitude_gains = scaleAttitudeResponse(p.attitude_gains, time_scale);
  p.mocap_position_noise_std_m = 0.0;
  QuadrotorSim sim(p);
  const double hover_pwm = thrustToPwm(p.thrust_map, p.mass_kg * p.gravity_mps2);
  QuadrotorState start;
  start.position_m = Eigen::Vector3d(0.0, 0.0, 1.5);
  start.motor_thrust_n = Eigen::Vector4d::Constant(0.25 * p.mass_kg * p.gravity_mps2);
  sim.resetToState(start);
  CrazyflieCommand c;
  sim.setCommand(c, 0.0);  // Unlock.
  c.thrust_pwm = hover_pwm;
  for (double t = 0.0; t < 0.5; t += 0.01) sim.setCommand(c, t);  // Settle level.
  c.roll_rad = 20.0 * kDeg;
  const double t0 = 0.5;
  for (int k = 0; k <= 1000; ++k) {
    const double t = t0 + 0.001 * k;
    sim.setCommand(c, t);
    const double roll = eulerZxyFromRotation(sim.state().orientation.toRotationMatrix()).x();
    if (roll >= 0.632 * c.roll_rad) return t - t0;
  }
  return std::nan("");
}

// GIVEN the attitude loop scaled by 0.7, 1 and 1.3 THEN a 20° roll step reaches 63 % in
// 0.7, 1 and 1.3 times the nominal time (within 5 %), and the nominal is the documented ~0.15 s.
TEST(Perturbation, AttitudeTimeScaleStretchesTheStepResponse) {
  const double nominal = rollStepRiseTime(1.0);
  EXPECT_NEAR(nominal, 0.15, 0.02);
  for (double s : {0.7, 0.85, 1.15, 1.3}) {
    const double t63 = rollStepRiseTime(s);
    std::printf("[ attitude ] scale %.2f: 63 %% in %.3f s (nominal %.3f s, ratio %.3f)\n", s, t63,
                nominal, t63 / nominal);
    EXPECT_NEAR(t63 / nominal, s, 0.05 * s) << "scale " << s;
  }
}

// GIVEN a thrust axis pitched 2° forward WHEN the attitude loop holds the body level at hover
// thrust THEN the vehicle accelerates forward (+x) at g·sin 2° and keeps its height.
TEST(Perturbation, TrimTiltsTheThrustAxisAgainstLevel) {
  QuadrotorSimParams p = crazyflie2SimParams();
  p.thrust_axis_tilt_rad = Eigen::Vector2d(0.0, 2.0 * kDeg);
  QuadrotorSim sim(p);
  QuadrotorState start;
  start.position_m = Eigen::Vector3d(0.0, 0.0, 1.5);
  start.motor_thrust_n = Eigen::Vector4d::Constant(0.25 * p.mass_kg * p.gravity_mps2);
  sim.resetToState(start);
  CrazyflieCommand c;
  sim.setCommand(c, 0.0);
  c.thrust_pwm = thrustToPwm(p.thrust_map, p.mass_kg * p.gravity_mps2);
  for (double t = 0.0; t <= 1.0 + 1e-9; t += 0.01) sim.setCommand(c, t);
  const QuadrotorState& s = sim.state();
  const double ax = 2.0 * s.position_m.x() / (1.0 * 1.0);
  EXPECT_NEAR(ax, kGravity_mps2 * std::sin(2.0 * kDeg),
              0.05 * kGravity_mps2 * std::sin(2.0 * kDeg));
  EXPECT_NEAR(s.position_m.y(), 0.0, 0.005);
  EXPECT_NEAR(s.position_m.z(), 1.5, 0.01);
  EXPECT_LT(tiltAngle(s.orientation.toRotationMatrix()), 0.2 * kDeg);  // Held level.

  p.thrust_axis_tilt_rad = Eigen::Vector2d(0.0, 11.0 * kDeg);
  EXPECT_TRUE(hasError(p.validate(), "thrust_axis_tilt_rad"));
}

// GIVEN 20 % dropouts THEN about 20 % of 10,000 poses never arrive, and those that do are the
// very samples (same noise) the simulator without dropouts delivers.
TEST(Perturbation, DropoutsLosePosesWithoutChangingTheOthers) {
  QuadrotorSimParams p = crazyflie2SimParams();
  QuadrotorSim full(p);
  p.mocap_dropout_fraction = 0.2;
  QuadrotorSim lossy(p);
  std::vector<MocapSample> all;
  int delivered = 0, different = 0;
  MocapSample s;
  for (int k = 1; k <= 10000; ++k) {
    const double t = 0.01 * k;
    full.stepTo(t);
    lossy.stepTo(t);
    while (full.popMocap(t, &s)) all.push_back(s);
    while (lossy.popMocap(t, &s)) {
      ++delivered;
      const auto it = std::find_if(all.begin(), all.end(), [&](const MocapSample& a) {
        return std::fabs(a.sample_time_s - s.sample_time_s) < 1e-9;
      });
      if (it == all.end() || it->position_m != s.position_m) ++different;
    }
  }
  EXPECT_NEAR(delivered, 8000, 150);  // 3.7 σ of the binomial.
  EXPECT_EQ(different, 0);
  p.mocap_dropout_fraction = 0.95;
  EXPECT_TRUE(hasError(p.validate(), "mocap_dropout_fraction"));
}

// GIVEN outages of 0.3 s at t = 1 s and 0.1 s at t = 2 s at 100 Hz THEN exactly the poses captured
// in [1, 1.3) and [2, 2.1) s never arrive, and every other pose is the one the simulator without
// outages delivers (same noise).
TEST(Perturbation, OutagesLoseThePosesOfTheirWindowOnly) {
  QuadrotorSimParams p = crazyflie2SimParams();
  QuadrotorSim full(p);
  p.mocap_outages = {MocapOutage{2.0, 0.1}, MocapOutage{1.0, 0.3}};
  ASSERT_TRUE(p.validate().empty());
  QuadrotorSim lossy(p);
  std::vector<MocapSample> kept;
  int lost_in = 0, lost_out = 0, different = 0;
  MocapSample s;
  for (int k = 1; k <= 400; ++k) {
    const double t = 0.01 * k;
    full.stepTo(t);
    lossy.stepTo(t);
    kept.clear();
    while (lossy.popMocap(t, &s)) kept.push_back(s);
    while (full.popMocap(t, &s)) {
      const bool in = (s.sample_time_s > 0.9995 && s.sample_time_s < 1.2995) ||
                      (s.sample_time_s > 1.9995 && s.sample_time_s < 2.0995);
      const auto it = std::find_if(kept.begin(), kept.end(), [&](const MocapSample& a) {
        return std::fabs(a.sample_time_s - s.sample_time_s) < 1e-9;
      });
      if (it == kept.end()) {
        (in ? lost_in : lost_out) += 1;
      } else if (in || it->position_m != s.position_m) {
        ++different;
      }
    }
  }
  EXPECT_EQ(lost_in, 40);
  EXPECT_EQ(lost_out, 0);
  EXPECT_EQ(different, 0);
  p.mocap_outages = {MocapOutage{1.0, 0.0}, MocapOutage{std::nan(""), 0.1}};
  const std::vector<std::string> e = p.validate();
  EXPECT_TRUE(hasError(e, "mocap_outages[0].duration_s"));
  EXPECT_TRUE(hasError(e, "mocap_outages[1].start_s"));
}

// GIVEN radio latency 0, 15 ms or 20 ms at 100 Hz THEN the setpoint the firmware tracks at each
// control step is the command of that step, or of two steps before.
TEST(Perturbation, RadioLatencyDeliversCommandsLate) {
  for (double latency : {0.0, 0.015, 0.020}) {
    ClosedLoopConfig c = nominalFlight("box", PilotProfile::kBangBang, 2);
    c.duration_s = 12.0;
    c.radio_latency_s = latency;
    const int lag_steps = latency > 0.0 ? 2 : 0;
    std::vector<CrazyflieCommand> sent;
    int compared = 0, wrong = 0;
    runClosedLoop(c, [&](const ClosedLoopStep& step) {
      sent.push_back(step.decision->command);
      const std::size_t k = sent.size() - 1;
      if (step.truth->thrust_locked || k < static_cast<std::size_t>(lag_steps)) return;
      const CrazyflieCommand& want = sent[k - lag_steps];
      if (want.thrust_pwm < c.sim.thrust_deadband_pwm) return;
      ++compared;
      if (step.truth->setpoint.roll_rad != want.roll_rad ||
          step.truth->setpoint.thrust_pwm != want.thrust_pwm) {
        ++wrong;
      }
    });
    EXPECT_GT(compared, 500) << latency;
    EXPECT_EQ(wrong, 0) << latency;
  }
}

// Applying a drawn perturbation sets the documented fields and the configured latency.
TEST(Perturbation, ApplySetsVehicleMocapRadioAndConfiguredLatency) {
  Perturbation p;
  p.mocap_latency_s = 0.04;
  p.mocap_rate_hz = 200.0;
  p.radio_latency_s = 0.01;
  p.latency_config_error_s = -0.008;
  p.mass_scale = 1.1;
  p.thrust_scale = 0.9;
  p.motor_lag_scale = 2.0;
  p.wind_mps2 = Eigen::Vector2d(0.3, -0.4);
  ClosedLoopConfig c = nominalFlight("box", PilotProfile::kNovice, 1);
  const ClosedLoopConfig nominal = c;
  applyPerturbation(p, &c);
  EXPECT_DOUBLE_EQ(c.latency_compensation_s, 0.042);
  EXPECT_DOUBLE_EQ(c.radio_latency_s, 0.01);
  EXPECT_DOUBLE_EQ(c.sim.mocap_latency_s, 0.04);
  EXPECT_DOUBLE_EQ(c.sim.mass_kg, 1.1 * nominal.sim.mass_kg);
  EXPECT_DOUBLE_EQ(pwmToThrust(c.sim.thrust_map, 40000.0),
                   0.9 * pwmToThrust(nominal.sim.thrust_map, 40000.0));
  EXPECT_DOUBLE_EQ(c.sim.motor_time_constant_s, 0.06);
  EXPECT_NEAR(c.sim.wind_mean_force_n.head<2>().norm() / c.sim.mass_kg, 0.5, 1e-12);
  // The rectifier is not told.
  EXPECT_EQ(c.rectifier.acceleration_map.mass_kg, nominal.rectifier.acceleration_map.mass_kg);
  EXPECT_EQ(c.rectifier.thrust_map.c2_n_per_pwm2, nominal.rectifier.thrust_map.c2_n_per_pwm2);
  EXPECT_TRUE(c.sim.validate().empty());

  // The braking model predicts over the radio latency itself.
  ClosedLoopConfig b = nominalFlight("box", PilotProfile::kNovice, 1);
  b.rectifier = test::crazyflieRectifier(AttitudeModel::kExact, true, BarrierModelKind::kBraking);
  applyPerturbation(p, &b);
  EXPECT_DOUBLE_EQ(b.latency_compensation_s, 0.032);
  EXPECT_DOUBLE_EQ(b.rectifier.braking.radio_latency_s, 0.01);
  EXPECT_EQ(b.rectifier.braking.attitude_time_constant_s,
            test::crazyflieBraking().attitude_time_constant_s);
}

}  // namespace
}  // namespace cbf_teleop
