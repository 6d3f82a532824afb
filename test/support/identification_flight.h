// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// A simulated flight for the vehicle identification tests (core and bag): QuadrotorSim with a
// mass that is not the configured one, hover and roll/pitch doublets.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "cbf_teleop/analysis/vehicle_identification.h"
#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/sim/quadrotor_sim.h"

namespace cbf_teleop {
namespace test {

constexpr double kDeg = M_PI / 180.0;
constexpr double kConfiguredMass_kg = 0.033;  // config/crazyflie2.yaml

/// The analysis parameters with config/crazyflie2.yaml's thrust map and mass.
inline IdentificationParams identificationParams() {
  IdentificationParams p;
  p.thrust_map = crazyflie2ThrustMap();
  p.configured_mass_kg = kConfiguredMass_kg;
  return p;
}

// Roll and pitch doublets every 1.5 s from t = 4 s, level otherwise.
inline CrazyflieCommand attitudeScript(double t) {
  CrazyflieCommand c;
  if (t < 4.0) return c;
  const double phase = std::fmod(t - 4.0, 1.5);
  const double cycle = std::floor((t - 4.0) / 1.5);
  const double angle = phase < 0.3 ? 6.0 * kDeg : phase < 0.6 ? -6.0 * kDeg : 0.0;
  if (static_cast<int>(cycle) % 2 == 0) {
    c.roll_rad = angle;
  } else {
    c.pitch_rad = angle;
  }
  return c;
}

// A flight of QuadrotorSim (Crazyflie 2.x, firmware-like attitude loop) whose mass is not the
// configured one: take off, hover at 1 m, then doublets, with a height PD that knows the true
// mass; commands at 100 Hz, mocap at 100 Hz stamped at capture.
struct SimFlight {
  std::vector<TimedPose> poses;
  std::vector<TimedCommand> commands;
};

inline SimFlight flySim(double true_mass_kg, double duration_s) {
  QuadrotorSimParams p = crazyflie2SimParams();
  p.mass_kg = true_mass_kg;
  QuadrotorSim sim(p);
  EXPECT_TRUE(sim.valid());
  sim.reset(Eigen::Vector3d::Zero(), 0.0, 0.0);
  SimFlight f;
  for (double t = 0.0; t < duration_s; t += 0.01) {
    const QuadrotorState& s = sim.state();
    CrazyflieCommand c = attitudeScript(t);
    if (t >= 0.05) {
      const double a =
          std::clamp(4.0 * (1.0 - s.position_m.z()) - 3.0 * s.velocity_mps.z(), -3.0, 3.0);
      const double tilt = tiltAngle(s.orientation.toRotationMatrix());
      c.thrust_pwm = thrustToPwm(p.thrust_map, true_mass_kg * (kGravity_mps2 + a) / std::cos(tilt));
    }
    sim.setCommand(c, t);
    f.commands.push_back(TimedCommand{t, c});
    sim.stepTo(t + 0.01);
    MocapSample m;
    while (sim.popMocap(t + 0.01, &m)) {
      f.poses.push_back(TimedPose{m.sample_time_s, m.position_m, m.orientation});
    }
  }
  return f;
}

// The simulator's own attitude step response: the time to 63 % of a 5° roll step at hover.
inline double simRiseTime63(double true_mass_kg) {
  QuadrotorSimParams p = crazyflie2SimParams();
  p.mass_kg = true_mass_kg;
  QuadrotorSim sim(p);
  sim.reset(Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, 0.0);
  const double hover_pwm = thrustToPwm(p.thrust_map, true_mass_kg * kGravity_mps2);
  sim.setCommand(CrazyflieCommand{}, 0.0);
  const double t_step = 0.5;
  for (double t = 0.01; t < 2.0; t += 0.001) {
    CrazyflieCommand c{t >= t_step ? 5.0 * kDeg : 0.0, 0.0, 0.0, hover_pwm};
    sim.setCommand(c, t);
    sim.stepTo(t + 0.001);
    const double roll = eulerZxyFromRotation(sim.state().orientation.toRotationMatrix()).x();
    if (t >= t_step && roll >= 0.632 * 5.0 * kDeg) return t + 0.001 - t_step;
  }
  return -1.0;
}

}  // namespace test
}  // namespace cbf_teleop
