// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// GIVEN the double integrator the paper assumes (eq. (9)), WHEN adversarial pilots push into
// every face and corner of each of the paper's three safe sets at full, hover and zero thrust,
// THEN no engaged barrier goes below −1e-4 m with 1 kHz steps; AND a careful pilot well inside is
// never changed. The plant applies the rectified command through the same acceleration map the
// rectifier assumes, so this isolates the ECBF-QP from attitude lag (test_closed_loop_sim covers
// that).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include "cbf_teleop/core/rectifier.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

using test::crazyflieRectifier;
using test::scenarioBarriers;

constexpr double kMaxTilt_rad = 30.0 * M_PI / 180.0;
constexpr double kPwmMax = 60000.0;

struct PlantState {
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  double tilt_rad = 0.0;  // of the last command (attitude is instantaneous in this plant)
};

/// A pilot sees the true state and the time and returns a command.
using Pilot = std::function<CrazyflieCommand(const PlantState&, double)>;

struct RunResult {
  double min_h_m = 1e9;  // over engaged barriers and all steps
  std::string worst_barrier;
  int overridden_steps = 0;
  int relaxed_steps = 0;
  int steps = 0;
};

struct Variant {
  const char* name;
  AttitudeModel model;
  bool measured_tilt;
};

const Variant kVariants[] = {
    {"small_angle", AttitudeModel::kSmallAngle, false},
    {"exact", AttitudeModel::kExact, false},
    {"exact_measured_tilt", AttitudeModel::kExact, true},
};

RunResult fly(const Variant& variant, const std::string& scenario, const Eigen::Vector3d& start,
              double yaw_rad, const Pilot& pilot, double duration_s, double dt_s) {
  RectifierParams params = crazyflieRectifier(variant.model, variant.measured_tilt);
  params.attitude_lag_compensation_s = 0.0;  // this plant has no attitude lag
  Rectifier rectifier(params, scenarioBarriers(scenario));
  PlantState x;
  x.r = start;
  RectifierResult out;
  RunResult result;
  const int steps = static_cast<int>(std::lround(duration_s / dt_s));
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt_s;
    VehicleState state;
    state.position_m = x.r;
    state.velocity_mps = x.v;
    state.yaw_rad = yaw_rad;
    state.tilt_rad = x.tilt_rad;
    rectifier.step(pilot(x, t), state, t, &out);
    EXPECT_TRUE(out.input_valid);
    for (int i = 0; i < out.num_barriers; ++i) {
      if (out.barriers[i].engaged && out.barriers[i].h_m < result.min_h_m) {
        result.min_h_m = out.barriers[i].h_m;
        result.worst_barrier = rectifier.barriers()[i].name;
      }
    }
    result.overridden_steps += out.overridden ? 1 : 0;
    result.relaxed_steps += out.qp.status == QpStatus::kRelaxed ? 1 : 0;
    // The plant: eq. (9) driven by the acceleration the command produces (zero-order hold).
    const AttitudeThrust applied{out.command.roll_rad, out.command.pitch_rad,
                                 pwmToThrust(params.thrust_map, out.command.thrust_pwm)};
    const double tilt_after = tiltAngle(rotationZxy(applied.roll_rad, applied.pitch_rad, yaw_rad));
    const Eigen::Vector3d a = params.acceleration_map.toAcceleration(applied, yaw_rad, tilt_after);
    x.tilt_rad = tilt_after;
    x.r += x.v * dt_s + 0.5 * a * dt_s * dt_s;
    x.v += a * dt_s;
    ++result.steps;
  }
  return result;
}

/// Full stick in the yaw-aligned frame: pitch = s_x·θ_max moves +x', roll = −s_y·θ_max moves
/// +y'; thrust fixed.
Pilot fullStick(int sx, int sy, double thrust_pwm) {
  return [=](const PlantState&, double) {
    return CrazyflieCommand{-sy * kMaxTilt_rad, sx * kMaxTilt_rad, 0.0, thrust_pwm};
  };
}

const double kThrusts[] = {0.0, 42000.0, kPwmMax};  // zero, about hover, full

struct Case {
  std::string scenario;
  Eigen::Vector3d start;
};

std::vector<Case> adversarialStarts() {
  return {
      {"box", {0.0, 0.0, 0.8}},      {"box", {0.9, -0.9, 0.65}},     {"tube", {0.7, 0.0, 0.8}},
      {"tube", {0.0, -0.7, 0.9}},    {"obstacle", {-0.7, 0.0, 0.8}}, {"obstacle", {0.0, -0.8, 0.8}},
      {"obstacle", {0.7, 0.7, 0.7}},
  };
}

TEST(ClosedLoopDoubleIntegrator, FullStickIntoEveryFaceAndCornerStaysSafeAt1kHz) {
  double worst_1khz = 1e9;
  double worst_100hz = 1e9;
  for (const Variant& variant : kVariants) {
    for (const Case& c : adversarialStarts()) {
      for (double yaw : {0.0, 0.7}) {
        for (int sx = -1; sx <= 1; ++sx) {
          for (int sy = -1; sy <= 1; ++sy) {
            for (double thrust : kThrusts) {
              const Pilot pilot = fullStick(sx, sy, thrust);
              const RunResult r = fly(variant, c.scenario, c.start, yaw, pilot, 6.0, 1e-3);
              EXPECT_GE(r.min_h_m, -1e-4)
                  << variant.name << " " << c.scenario << " start " << c.start.transpose()
                  << " yaw " << yaw << " stick " << sx << "," << sy << " thrust " << thrust << ": "
                  << r.worst_barrier;
              worst_1khz = std::min(worst_1khz, r.min_h_m);
              worst_100hz = std::min(
                  worst_100hz, fly(variant, c.scenario, c.start, yaw, pilot, 6.0, 1e-2).min_h_m);
            }
          }
        }
      }
    }
  }
  RecordProperty("worst_h_1khz_m", std::to_string(worst_1khz));
  RecordProperty("worst_h_100hz_m", std::to_string(worst_100hz));
  std::printf(
      "[ closed loop ] worst h over all adversarial runs: %.3g m at 1 kHz, %.3g m at 100 Hz\n",
      worst_1khz, worst_100hz);
  // At 100 Hz the zero-order hold adds an O(dt) error; a centimetre would already be a defect.
  EXPECT_GE(worst_100hz, -5e-3);
}

/// Closed-loop adversaries: always full stick along the tube's tangent (the centripetal demand
/// grows with speed) or straight at the obstacle's centre, or bang-bang random sticks.
TEST(ClosedLoopDoubleIntegrator, ClosedLoopAdversariesStaySafe) {
  const Pilot tangential = [](const PlantState& x, double) {
    const Eigen::Vector2d tangent(-x.r.y(), x.r.x());
    const Eigen::Vector2d d = tangent.normalized();
    return CrazyflieCommand{-d.y() * kMaxTilt_rad, d.x() * kMaxTilt_rad, 0.0, 42000.0};
  };
  const Pilot rammer = [](const PlantState& x, double t) {
    const Eigen::Vector2d d = -Eigen::Vector2d(x.r.x(), x.r.y()).normalized();
    return CrazyflieCommand{-d.y() * kMaxTilt_rad, d.x() * kMaxTilt_rad, 0.0,
                            std::fmod(t, 4.0) < 2.0 ? 0.0 : kPwmMax};
  };
  for (const Variant& variant : kVariants) {
    const RunResult t = fly(variant, "tube", {0.7, 0.0, 0.8}, 0.0, tangential, 30.0, 1e-3);
    EXPECT_GE(t.min_h_m, -1e-4) << variant.name << " tangential: " << t.worst_barrier;
    const RunResult o = fly(variant, "obstacle", {-0.8, 0.3, 0.8}, 0.0, rammer, 30.0, 1e-3);
    EXPECT_GE(o.min_h_m, -1e-4) << variant.name << " rammer: " << o.worst_barrier;
    EXPECT_GT(o.overridden_steps, 0);  // the rammer must actually have been stopped
  }
}

TEST(ClosedLoopDoubleIntegrator, RandomBangBangSticksStaySafe) {
  for (const Variant& variant : kVariants) {
    for (const char* scenario : {"box", "tube", "obstacle"}) {
      for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        std::mt19937_64 rng(seed);
        std::uniform_int_distribution<int> stick(-1, 1);
        std::uniform_real_distribution<double> hold(0.2, 1.5);
        std::uniform_int_distribution<int> thrust_index(0, 2);
        CrazyflieCommand current;
        double next_switch = 0.0;
        const Pilot pilot = [&](const PlantState&, double t) {
          if (t >= next_switch) {
            current = CrazyflieCommand{stick(rng) * kMaxTilt_rad, stick(rng) * kMaxTilt_rad, 0.0,
                                       kThrusts[thrust_index(rng)]};
            next_switch = t + hold(rng);
          }
          return current;
        };
        const Eigen::Vector3d start = std::string(scenario) == "box" ? Eigen::Vector3d(0, 0, 0.8)
                                      : std::string(scenario) == "tube"
                                          ? Eigen::Vector3d(0.7, 0, 0.8)
                                          : Eigen::Vector3d(-0.7, 0, 0.8);
        const RunResult r = fly(variant, scenario, start, 0.3 * seed, pilot, 60.0, 1e-3);
        EXPECT_GE(r.min_h_m, -1e-4)
            << variant.name << " " << scenario << " seed " << seed << ": " << r.worst_barrier;
      }
    }
  }
}

/// A careful pilot: a gentle PD toward slow circles of 0.3 m radius about a point well inside,
/// with small angles and thrust near hover. Never overridden, in any scenario.
TEST(ClosedLoopDoubleIntegrator, CarefulPilotIsNeverChanged) {
  struct Careful {
    Eigen::Vector3d centre;
    double radius_m;
  };
  const std::pair<const char*, Careful> cases[] = {
      {"box", {{0.0, 0.0, 0.8}, 0.3}},
      {"tube", {{0.0, 0.0, 0.8}, 0.7}},
      {"obstacle", {{0.0, 0.0, 0.8}, 0.7}},
  };
  for (const Variant& variant : kVariants) {
    const RectifierParams params = crazyflieRectifier(variant.model, variant.measured_tilt);
    for (const auto& [scenario, careful] : cases) {
      const Pilot pilot = [&, careful = careful](const PlantState& x, double t) {
        const double w = 0.3;  // rad/s
        const Eigen::Vector3d ref =
            careful.centre +
            careful.radius_m * Eigen::Vector3d(std::cos(w * t), std::sin(w * t), 0.0);
        const Eigen::Vector3d vref =
            careful.radius_m * w * Eigen::Vector3d(-std::sin(w * t), std::cos(w * t), 0.0);
        Eigen::Vector3d a = 1.0 * (ref - x.r) + 1.6 * (vref - x.v);
        a = a.cwiseMax(-1.0).cwiseMin(1.0);
        const AttitudeThrust att = params.acceleration_map.toAttitude(a, 0.0, x.tilt_rad);
        return CrazyflieCommand{att.roll_rad, att.pitch_rad, 0.0,
                                thrustToPwm(params.thrust_map, att.thrust_n)};
      };
      const Eigen::Vector3d start = careful.centre + Eigen::Vector3d(careful.radius_m, 0, 0);
      const RunResult r = fly(variant, scenario, start, 0.0, pilot, 60.0, 1e-2);
      EXPECT_EQ(r.overridden_steps, 0) << variant.name << " " << scenario;
      // Well inside: the tube's half-width is 0.1 m, so "well inside" is a few centimetres there.
      EXPECT_GT(r.min_h_m, 0.03) << variant.name << " " << scenario;
    }
  }
}

}  // namespace
}  // namespace cbf_teleop
