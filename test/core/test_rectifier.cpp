// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Rectifier: pilot command → u (eq. (6)) → ECBF QP (eq. (10), (11), (16)) → command (eq. (7),
// inverse of eq. (13)), on a Crazyflie in the paper's box (eq. (14)) with split poles.
//
// Hand values used below (box x, y ∈ [−1, 1], z ∈ [0.6, 1.0]; horizontal poles (1.5, 1.5)/s give
// k₁ = 3, k₀ = 2.25; vertical (8, 8)/s give k₁ = 16, k₀ = 64). For a face with inward unit
// normal n, h = n·r − d, ḣ = n·v, and the row of eq. (16) is (−n)·û ≤ k₁ḣ + k₀h:
//   box/x_max at x = 0.8, vₓ = 1:    h = 0.2,  ḣ = −1,  ûₓ ≤ 2.25·0.2 − 3·1 = −2.55
//   box/y_min at y = −0.8, v_y = −1: h = 0.2,  ḣ = −1,  û_y ≥ 2.55
//   box/z_max at z = 0.95, v_z = 0.5: h = 0.05, ḣ = −0.5, û_z ≤ 64·0.05 − 16·0.5 = −4.8
// Crazyflie: F(PWM) = 4·(c2·PWM² + c1·PWM + c0); F(60000) = 0.556788 N (û_z ≤ 7.062 m/s² level),
// F(0) = 0.002194 N; hover m·g = 0.32373 N at PWM 41799.5089.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cbf_teleop/core/rectifier.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = M_PI / 180.0;
constexpr double kHoverPwm = 41799.508891466816;  // hand value, see the file comment
constexpr double kMass_kg = 0.033;

struct Config {
  AttitudeModel model;
  bool measured_tilt;
};

void PrintTo(const Config& c, std::ostream* os) {
  *os << (c.model == AttitudeModel::kExact ? "exact" : "small-angle")
      << (c.measured_tilt ? ", thrust from measured tilt" : "");
}

std::string configName(const ::testing::TestParamInfo<Config>& info) {
  return std::string(info.param.model == AttitudeModel::kExact ? "Exact" : "SmallAngle") +
         (info.param.measured_tilt ? "MeasuredTilt" : "CommandTilt");
}

const Config kAllConfigs[] = {{AttitudeModel::kSmallAngle, false},
                              {AttitudeModel::kSmallAngle, true},
                              {AttitudeModel::kExact, false},
                              {AttitudeModel::kExact, true}};

std::vector<NamedBarrier> boxBarriers() {
  std::vector<NamedBarrier> barriers;
  const std::vector<std::string> errors =
      buildBarriers({test::paperBox()}, test::splitPoles(), &barriers);
  EXPECT_TRUE(errors.empty());
  EXPECT_EQ(barriers.size(), 6u);
  return barriers;
}

/// The box of eq. (14) with faces far away (±100 m): only the input limits can bind.
std::vector<NamedBarrier> hugeBoxBarriers() {
  BoxSpec box = test::paperBox();
  box.min_m = Eigen::Vector3d(-100.0, -100.0, -100.0);
  box.max_m = Eigen::Vector3d(100.0, 100.0, 100.0);
  std::vector<NamedBarrier> barriers;
  EXPECT_TRUE(buildBarriers({box}, test::splitPoles(), &barriers).empty());
  return barriers;
}

VehicleState vehicle(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double yaw_rad = 0.0,
                     double tilt_rad = 0.0) {
  VehicleState s;
  s.position_m = p;
  s.velocity_mps = v;
  s.yaw_rad = yaw_rad;
  s.tilt_rad = tilt_rad;
  return s;
}

CrazyflieCommand pilotCommand(double roll_deg, double pitch_deg, double yaw_rate_radps,
                              double pwm) {
  return CrazyflieCommand{roll_deg * kDeg, pitch_deg * kDeg, yaw_rate_radps, pwm};
}

int barrierIndex(const Rectifier& rect, const std::string& name) {
  for (size_t i = 0; i < rect.barriers().size(); ++i) {
    if (rect.barriers()[i].name == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no barrier " << name;
  return 0;
}

const BarrierStatus& status(const Rectifier& rect, const RectifierResult& r,
                            const std::string& name) {
  return r.barriers[barrierIndex(rect, name)];
}

std::vector<std::string> activeBarriers(const Rectifier& rect, const RectifierResult& r) {
  std::vector<std::string> names;
  for (int i = 0; i < r.num_barriers; ++i) {
    if (r.barriers[i].active) names.push_back(rect.barriers()[i].name);
  }
  return names;
}

/// Largest pitch a rectified command may have: RectifierParams::max_tilt_rad for every model
/// (the exact model's rows alone would admit atan(tan θ_max / cos θ_max), 33.7° for 30°).
double pitchLimit(const RectifierParams& p) { return p.max_tilt_rad; }

/// Empty when the command is finite and within the tilt and PWM limits; else what is wrong.
std::string limitViolation(const CrazyflieCommand& c, const RectifierParams& p) {
  std::ostringstream s;
  if (!std::isfinite(c.roll_rad) || !std::isfinite(c.pitch_rad) ||
      !std::isfinite(c.yaw_rate_radps) || !std::isfinite(c.thrust_pwm)) {
    s << "non-finite command";
  } else if (std::abs(c.roll_rad) > p.max_tilt_rad + 1e-9) {
    s << "roll " << c.roll_rad / kDeg << " deg";
  } else if (std::abs(c.pitch_rad) > pitchLimit(p) + 1e-9) {
    s << "pitch " << c.pitch_rad / kDeg << " deg";
  } else if (!(c.thrust_pwm >= p.thrust_map.pwm_min && c.thrust_pwm <= p.thrust_map.pwm_max)) {
    s << "PWM " << c.thrust_pwm;
  }
  return s.str();
}

std::string describe(const CrazyflieCommand& pilot, const VehicleState& s) {
  std::ostringstream o;
  o << "pilot (" << pilot.roll_rad << ", " << pilot.pitch_rad << ", " << pilot.thrust_pwm
    << ") at p = (" << s.position_m.transpose() << "), v = (" << s.velocity_mps.transpose()
    << "), yaw " << s.yaw_rad << ", tilt " << s.tilt_rad;
  return o.str();
}

class RectifierTest : public ::testing::TestWithParam<Config> {
 protected:
  RectifierTest()
      : params_(withoutLagCompensation(
            test::crazyflieRectifier(GetParam().model, GetParam().measured_tilt))),
        rect_(params_, boxBarriers()) {}

  /// The hand values below are for the paper's instantaneous double integrator.
  static RectifierParams withoutLagCompensation(RectifierParams p) {
    p.attitude_lag_compensation_s = 0.0;
    return p;
  }

  bool exact() const { return GetParam().model == AttitudeModel::kExact; }
  /// True when the thrust magnitude does not depend on the command's angles (t_z = κF/m with κ
  /// fixed): then a purely horizontal change leaves the thrust alone.
  bool thrustDecoupled() const { return !exact() || GetParam().measured_tilt; }

  RectifierResult step(const CrazyflieCommand& pilot, const VehicleState& s) {
    RectifierResult r;
    rect_.step(pilot, s, t_s_, &r);
    t_s_ += 0.01;
    return r;
  }

  /// The command sent realises û: toAcceleration(command) = û.
  void expectCommandRealisesUHat(const RectifierResult& r, const VehicleState& s) const {
    const Eigen::Vector3d a =
        params_.acceleration_map.toAcceleration(r.rectified, s.yaw_rad, s.tilt_rad);
    EXPECT_LT((a - r.u_hat_mps2).norm(), 1e-9)
        << a.transpose() << " vs " << r.u_hat_mps2.transpose();
    EXPECT_EQ(r.rectified.roll_rad, r.command.roll_rad);
    EXPECT_EQ(r.rectified.pitch_rad, r.command.pitch_rad);
    EXPECT_NEAR(pwmToThrust(params_.thrust_map, r.command.thrust_pwm), r.rectified.thrust_n, 1e-9);
  }

  void expectOnlyActive(const RectifierResult& r, const std::string& name) const {
    const std::vector<std::string> active = activeBarriers(rect_, r);
    ASSERT_EQ(active.size(), 1u);
    EXPECT_EQ(active[0], name);
  }

  RectifierParams params_;
  Rectifier rect_;
  double t_s_ = 0.0;
};

INSTANTIATE_TEST_SUITE_P(AllMaps, RectifierTest, ::testing::ValuesIn(kAllConfigs), configName);

// ---------------------------------------------------------------------------------------------
// (1) Pass-through.
// ---------------------------------------------------------------------------------------------

TEST_P(RectifierTest, SafePilotPassesBitForBit) {
  std::mt19937_64 rng(7 + static_cast<int>(GetParam().model) * 2 + GetParam().measured_tilt);
  std::uniform_real_distribution<double> xy(-0.5, 0.5);
  std::uniform_real_distribution<double> z(0.7, 0.9);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, 3.0 * kDeg);
  std::uniform_real_distribution<double> angle(-3.0 * kDeg, 3.0 * kDeg);
  std::uniform_real_distribution<double> yaw_rate(-1.0, 1.0);
  std::uniform_real_distribution<double> pwm(37000.0, 46000.0);
  for (int i = 0; i < 500; ++i) {
    const VehicleState s =
        vehicle({xy(rng), xy(rng), z(rng)}, Eigen::Vector3d::Zero(), yaw(rng), tilt(rng));
    const CrazyflieCommand pilot{angle(rng), angle(rng), yaw_rate(rng), pwm(rng)};
    SCOPED_TRACE(describe(pilot, s));
    const RectifierResult r = step(pilot, s);
    ASSERT_TRUE(r.input_valid);
    EXPECT_EQ(r.command.roll_rad, pilot.roll_rad);
    EXPECT_EQ(r.command.pitch_rad, pilot.pitch_rad);
    EXPECT_EQ(r.command.yaw_rate_radps, pilot.yaw_rate_radps);
    EXPECT_EQ(r.command.thrust_pwm, pilot.thrust_pwm);
    EXPECT_FALSE(r.overridden);
    EXPECT_EQ(r.qp.status, QpStatus::kOptimal);
    EXPECT_EQ(r.qp.active.size, 0);
    EXPECT_TRUE(activeBarriers(rect_, r).empty());
    EXPECT_EQ(r.u_hat_mps2, r.u_mps2);
    EXPECT_EQ(r.num_barriers, 6);
    EXPECT_EQ(r.num_qp_rows, kInputLimitRows + 6);
    for (int b = 0; b < r.num_barriers; ++b) {
      EXPECT_TRUE(r.barriers[b].engaged);
      EXPECT_EQ(r.barriers[b].multiplier, 0.0);
    }
    if (::testing::Test::HasFailure()) break;  // one bad case is enough output
  }
}

TEST_P(RectifierTest, InputLimitsNeverChangeACommandWithinThem) {
  // RectifierParams::max_tilt_rad: "a pilot inside the limits is never changed by them" — also at
  // the corners |φ| = |θ| = θ_max and at the PWM ends.
  Rectifier rect(params_, hugeBoxBarriers());
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, 40.0 * kDeg);
  std::uniform_real_distribution<double> pwm(0.0, 60000.0);
  const double limit = params_.max_tilt_rad;
  auto pick = [&](double x) {  // a third of the draws at ±limit exactly
    const double u = unit(rng);
    if (u > 0.66) return limit;
    if (u < -0.66) return -limit;
    return x * limit;
  };
  for (int i = 0; i < 1000; ++i) {
    const VehicleState s = vehicle({0.0, 0.0, 0.0}, Eigen::Vector3d::Zero(), yaw(rng), tilt(rng));
    double thrust_pwm = pwm(rng);
    if (i % 7 == 0) thrust_pwm = 60000.0;
    if (i % 7 == 1) thrust_pwm = 0.0;
    const CrazyflieCommand pilot{pick(unit(rng)), pick(unit(rng)), 0.2, thrust_pwm};
    SCOPED_TRACE(describe(pilot, s));
    RectifierResult r;
    rect.step(pilot, s, 0.01 * i, &r);
    EXPECT_EQ(r.command.roll_rad, pilot.roll_rad);
    EXPECT_EQ(r.command.pitch_rad, pilot.pitch_rad);
    EXPECT_EQ(r.command.thrust_pwm, pilot.thrust_pwm);
    EXPECT_FALSE(r.overridden);
    if (::testing::Test::HasFailure()) break;
  }
}

// ---------------------------------------------------------------------------------------------
// (2) Unsafe input is changed on the right axis only.
// ---------------------------------------------------------------------------------------------

TEST_P(RectifierTest, FastTowardPlusXWallReducesPitchOnly) {
  const VehicleState s = vehicle({0.8, 0.0, 0.8}, {1.0, 0.0, 0.0}, 0.0, 0.1);
  const CrazyflieCommand pilot = pilotCommand(5.0, 30.0, 0.4, kHoverPwm);
  const RectifierResult r = step(pilot, s);
  ASSERT_TRUE(r.input_valid);
  EXPECT_EQ(r.qp.status, QpStatus::kOptimal);
  EXPECT_TRUE(r.overridden);
  expectOnlyActive(r, "box/x_max");

  // û = (−2.55, u_y, u_z): only the x component is changed, to the face's row.
  EXPECT_GT(r.u_mps2.x(), 4.0);  // full pitch
  EXPECT_NEAR(r.u_hat_mps2.x(), -2.55, 1e-9);
  EXPECT_NEAR(r.u_hat_mps2.y(), r.u_mps2.y(), 1e-9);
  EXPECT_NEAR(r.u_hat_mps2.z(), r.u_mps2.z(), 1e-9);
  // λ of W(û − u) + λ·a = 0 with a = (1, 0, 0) and W = I: λ = uₓ − ûₓ.
  const BarrierStatus& x_max = status(rect_, r, "box/x_max");
  EXPECT_GT(x_max.multiplier, 0.0);
  EXPECT_NEAR(x_max.multiplier, r.u_mps2.x() + 2.55, 1e-9);

  // Command: pitch reduced (braking), roll and yaw rate unchanged.
  EXPECT_LT(r.command.pitch_rad, 0.0);
  EXPECT_NEAR(r.command.roll_rad, pilot.roll_rad, 1e-9);
  EXPECT_EQ(r.command.yaw_rate_radps, pilot.yaw_rate_radps);
  if (!exact()) {
    EXPECT_NEAR(r.command.pitch_rad, -2.55 / kGravity_mps2, 1e-12);  // eq. (7)
  }
  if (thrustDecoupled()) {
    EXPECT_NEAR(r.rectified.thrust_n, r.pilot.thrust_n, 1e-9);
    EXPECT_NEAR(r.command.thrust_pwm, pilot.thrust_pwm, 1e-6);
  } else {
    // Exact map: the vertical share F·cos φ·cos θ is what is kept.
    EXPECT_NEAR(
        r.rectified.thrust_n * std::cos(r.rectified.roll_rad) * std::cos(r.rectified.pitch_rad),
        r.pilot.thrust_n * std::cos(pilot.roll_rad) * std::cos(pilot.pitch_rad), 1e-9);
  }
  expectCommandRealisesUHat(r, s);

  // h and ḣ of every face (h = distance inside, ḣ = its rate).
  struct Expected {
    const char* name;
    double h, h_dot;
  };
  for (const Expected& e : {Expected{"box/x_min", 1.8, 1.0}, Expected{"box/x_max", 0.2, -1.0},
                            Expected{"box/y_min", 1.0, 0.0}, Expected{"box/y_max", 1.0, 0.0},
                            Expected{"box/z_min", 0.2, 0.0}, Expected{"box/z_max", 0.2, 0.0}}) {
    const BarrierStatus& b = status(rect_, r, e.name);
    EXPECT_NEAR(b.h_m, e.h, 1e-12) << e.name;
    EXPECT_NEAR(b.h_dot_mps, e.h_dot, 1e-12) << e.name;
    EXPECT_TRUE(b.engaged) << e.name;
  }
}

TEST_P(RectifierTest, FastTowardMinusYWallReducesRoll) {
  // Positive roll accelerates −y: full roll toward the −y wall is cut back to a negative roll.
  const VehicleState s = vehicle({0.0, -0.8, 0.8}, {0.0, -1.0, 0.0}, 0.0, 0.1);
  const CrazyflieCommand pilot = pilotCommand(30.0, 5.0, -0.2, kHoverPwm);
  const RectifierResult r = step(pilot, s);
  EXPECT_EQ(r.qp.status, QpStatus::kOptimal);
  expectOnlyActive(r, "box/y_min");
  EXPECT_LT(r.u_mps2.y(), -4.0);
  EXPECT_NEAR(r.u_hat_mps2.y(), 2.55, 1e-9);
  EXPECT_NEAR(r.u_hat_mps2.x(), r.u_mps2.x(), 1e-9);
  EXPECT_NEAR(r.u_hat_mps2.z(), r.u_mps2.z(), 1e-9);
  const BarrierStatus& y_min = status(rect_, r, "box/y_min");
  EXPECT_NEAR(y_min.h_m, 0.2, 1e-12);
  EXPECT_NEAR(y_min.h_dot_mps, -1.0, 1e-12);
  EXPECT_NEAR(y_min.multiplier, 2.55 - r.u_mps2.y(), 1e-9);  // a = (0, −1, 0)

  EXPECT_LT(r.command.roll_rad, 0.0);
  EXPECT_EQ(r.command.yaw_rate_radps, pilot.yaw_rate_radps);
  if (!exact()) {
    EXPECT_NEAR(r.command.roll_rad, -2.55 / kGravity_mps2, 1e-12);  // eq. (7): φ = −a_y/g
    EXPECT_NEAR(r.command.pitch_rad, pilot.pitch_rad, 1e-12);
  }
  if (thrustDecoupled()) {
    EXPECT_NEAR(r.rectified.thrust_n, r.pilot.thrust_n, 1e-9);
  }
  expectCommandRealisesUHat(r, s);
}

TEST_P(RectifierTest, CeilingWithFullThrustReducesThrustOnly) {
  const VehicleState s = vehicle({0.0, 0.0, 0.95}, {0.0, 0.0, 0.5}, 0.0, 0.1);
  // The small-angle map keeps the angles whatever the thrust; the exact one keeps the horizontal
  // acceleration, so its angles are kept when they are zero.
  const CrazyflieCommand pilot =
      exact() ? pilotCommand(0.0, 0.0, 0.1, 60000.0) : pilotCommand(4.0, -4.0, 0.1, 60000.0);
  const RectifierResult r = step(pilot, s);
  EXPECT_EQ(r.qp.status, QpStatus::kOptimal);
  expectOnlyActive(r, "box/z_max");
  EXPECT_GT(r.u_mps2.z(), 5.0);
  EXPECT_NEAR(r.u_hat_mps2.z(), -4.8, 1e-9);
  EXPECT_NEAR(r.u_hat_mps2.x(), r.u_mps2.x(), 1e-9);
  EXPECT_NEAR(r.u_hat_mps2.y(), r.u_mps2.y(), 1e-9);
  const BarrierStatus& z_max = status(rect_, r, "box/z_max");
  EXPECT_NEAR(z_max.h_m, 0.05, 1e-12);
  EXPECT_NEAR(z_max.h_dot_mps, -0.5, 1e-12);
  EXPECT_NEAR(z_max.multiplier, r.u_mps2.z() + 4.8, 1e-9);

  EXPECT_NEAR(r.command.roll_rad, pilot.roll_rad, 1e-12);
  EXPECT_NEAR(r.command.pitch_rad, pilot.pitch_rad, 1e-12);
  // F = m·(g + û_z)/κ: κ = cos(tilt_measured) with measured tilt, else 1 (level or eq. (6)).
  const double kappa = GetParam().measured_tilt ? std::cos(0.1) : 1.0;
  EXPECT_NEAR(r.rectified.thrust_n, kMass_kg * (kGravity_mps2 - 4.8) / kappa, 1e-9);
  EXPECT_LT(r.command.thrust_pwm, 30000.0);
  if (!GetParam().measured_tilt) {
    EXPECT_NEAR(r.command.thrust_pwm, 25782.180016619, 1e-4);
  }
  expectCommandRealisesUHat(r, s);
}

// ---------------------------------------------------------------------------------------------
// (8) Yaw: the barrier acts on the world axis, whichever body axis that is.
// ---------------------------------------------------------------------------------------------

TEST_P(RectifierTest, YawNinetyDegreesPlusXWallLimitsRoll) {
  // ψ = 90°: body forward is world +y, body left is world −x, so positive roll accelerates +x.
  const VehicleState s = vehicle({0.8, 0.0, 0.8}, {1.0, 0.0, 0.0}, M_PI / 2, 0.1);
  const CrazyflieCommand pilot = pilotCommand(30.0, 5.0, 0.0, kHoverPwm);
  const RectifierResult r = step(pilot, s);
  EXPECT_EQ(r.qp.status, QpStatus::kOptimal);
  EXPECT_GT(r.u_mps2.x(), 4.0);
  expectOnlyActive(r, "box/x_max");
  EXPECT_NEAR(r.u_hat_mps2.x(), -2.55, 1e-9);
  EXPECT_NEAR(r.u_hat_mps2.y(), r.u_mps2.y(), 1e-9);
  EXPECT_NEAR(r.u_hat_mps2.z(), r.u_mps2.z(), 1e-9);
  EXPECT_LT(r.command.roll_rad, 0.0);
  if (!exact()) {
    EXPECT_NEAR(r.command.roll_rad, -2.55 / kGravity_mps2, 1e-12);
    EXPECT_NEAR(r.command.pitch_rad, pilot.pitch_rad, 1e-12);
  }
  expectCommandRealisesUHat(r, s);
}

TEST_P(RectifierTest, YawMinusNinetyDegreesPlusXWallLimitsRollWithTheOtherSign) {
  // ψ = −90°: body left is world +x, so negative roll accelerates +x; braking needs positive roll.
  const VehicleState s = vehicle({0.8, 0.0, 0.8}, {1.0, 0.0, 0.0}, -M_PI / 2, 0.1);
  const CrazyflieCommand pilot = pilotCommand(-30.0, -5.0, 0.0, kHoverPwm);
  const RectifierResult r = step(pilot, s);
  expectOnlyActive(r, "box/x_max");
  EXPECT_NEAR(r.u_hat_mps2.x(), -2.55, 1e-9);
  EXPECT_GT(r.command.roll_rad, 0.0);
  if (!exact()) {
    EXPECT_NEAR(r.command.roll_rad, 2.55 / kGravity_mps2, 1e-12);
    EXPECT_NEAR(r.command.pitch_rad, pilot.pitch_rad, 1e-12);
  }
  expectCommandRealisesUHat(r, s);
}

TEST_P(RectifierTest, YawHalfTurnPlusXWallLimitsPitchWithTheOtherSign) {
  // ψ = 180°: body forward is world −x, so negative pitch accelerates +x.
  const VehicleState s = vehicle({0.8, 0.0, 0.8}, {1.0, 0.0, 0.0}, M_PI, 0.1);
  const CrazyflieCommand pilot = pilotCommand(5.0, -30.0, 0.0, kHoverPwm);
  const RectifierResult r = step(pilot, s);
  expectOnlyActive(r, "box/x_max");
  EXPECT_NEAR(r.u_hat_mps2.x(), -2.55, 1e-9);
  EXPECT_NEAR(r.u_hat_mps2.y(), r.u_mps2.y(), 1e-9);
  EXPECT_GT(r.command.pitch_rad, 0.0);
  EXPECT_NEAR(r.command.roll_rad, pilot.roll_rad, 1e-9);
  if (!exact()) {
    EXPECT_NEAR(r.command.pitch_rad, 2.55 / kGravity_mps2, 1e-12);
  }
  expectCommandRealisesUHat(r, s);
}

TEST_P(RectifierTest, AnyYawBrakesAlongTheWorldAxis) {
  // The pilot pushes toward world +x at any heading; the rectified command brakes along world x
  // and leaves world y alone.
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  for (int i = 0; i < 100; ++i) {
    const double psi = yaw(rng);
    const VehicleState s = vehicle({0.8, 0.0, 0.8}, {1.0, 0.0, 0.0}, psi, 0.05);
    // Small-angle eq. (6): (θ, φ) = 20°·(cos ψ, sin ψ) gives a = (g·20°, 0).
    const CrazyflieCommand pilot{20.0 * kDeg * std::sin(psi), 20.0 * kDeg * std::cos(psi), 0.0,
                                 kHoverPwm};
    SCOPED_TRACE("yaw " + std::to_string(psi));
    const RectifierResult r = step(pilot, s);
    ASSERT_GT(r.u_mps2.x(), 2.0);
    expectOnlyActive(r, "box/x_max");
    EXPECT_NEAR(r.u_hat_mps2.x(), -2.55, 1e-9);
    EXPECT_NEAR(r.u_hat_mps2.y(), r.u_mps2.y(), 1e-9);
    if (!exact()) {
      EXPECT_NEAR(r.u_mps2.y(), 0.0, 1e-12);
      // eq. (7) with a = (−2.55, 0): φ = −2.55·sin ψ/g, θ = −2.55·cos ψ/g.
      EXPECT_NEAR(r.command.roll_rad, -2.55 * std::sin(psi) / kGravity_mps2, 1e-12);
      EXPECT_NEAR(r.command.pitch_rad, -2.55 * std::cos(psi) / kGravity_mps2, 1e-12);
    }
    expectCommandRealisesUHat(r, s);
    if (::testing::Test::HasFailure()) break;
  }
}

// ---------------------------------------------------------------------------------------------
// (3) Engagement.
// ---------------------------------------------------------------------------------------------

TEST_P(RectifierTest, FloorIsEngagedOnlyOnceTheVehicleIsAboveIt) {
  const CrazyflieCommand hover = pilotCommand(0.0, 0.0, 0.0, kHoverPwm);
  const CrazyflieCommand climb = pilotCommand(0.0, 0.0, 0.0, 60000.0);

  // Armed on the ground below the box: the floor is not enforced, every other face is.
  RectifierResult r = step(hover, vehicle({0.0, 0.0, 0.0}, Eigen::Vector3d::Zero()));
  EXPECT_FALSE(status(rect_, r, "box/z_min").engaged);
  EXPECT_NEAR(status(rect_, r, "box/z_min").h_m, -0.6, 1e-12);
  for (const char* name : {"box/x_min", "box/x_max", "box/y_min", "box/y_max", "box/z_max"}) {
    EXPECT_TRUE(status(rect_, r, name).engaged) << name;
  }
  EXPECT_EQ(r.num_qp_rows, kInputLimitRows + 5);
  EXPECT_EQ(r.command.thrust_pwm, hover.thrust_pwm);  // nothing jumps at arming
  EXPECT_FALSE(r.overridden);

  // Take-off at full thrust, climbing below the floor: still passes.
  r = step(climb, vehicle({0.0, 0.0, 0.0}, Eigen::Vector3d::Zero()));
  EXPECT_EQ(r.command.thrust_pwm, 60000.0);
  EXPECT_FALSE(r.overridden);
  r = step(climb, vehicle({0.0, 0.0, 0.3}, {0.0, 0.0, 1.0}));
  EXPECT_FALSE(status(rect_, r, "box/z_min").engaged);
  EXPECT_FALSE(r.overridden);

  // h = 0 at z = 0.6: engaged from here on.
  r = step(climb, vehicle({0.0, 0.0, 0.6}, {0.0, 0.0, 1.0}));
  EXPECT_TRUE(status(rect_, r, "box/z_min").engaged);
  EXPECT_EQ(r.num_qp_rows, kInputLimitRows + 6);

  // Dropping back below the floor now brings the floor row in: −û_z ≤ 64·(−0.05) ⇒ û_z ≥ 3.2.
  const VehicleState below = vehicle({0.0, 0.0, 0.55}, Eigen::Vector3d::Zero());
  r = step(hover, below);
  EXPECT_TRUE(status(rect_, r, "box/z_min").engaged);
  expectOnlyActive(r, "box/z_min");
  EXPECT_NEAR(r.u_hat_mps2.z(), 3.2, 1e-9);
  EXPECT_GT(r.command.thrust_pwm, hover.thrust_pwm + 1000.0);
  EXPECT_TRUE(r.overridden);

  // reset() forgets it: below the floor again means not enforced.
  rect_.reset();
  r = step(hover, below);
  EXPECT_FALSE(status(rect_, r, "box/z_min").engaged);
  EXPECT_TRUE(status(rect_, r, "box/z_max").engaged);
  EXPECT_EQ(r.command.thrust_pwm, hover.thrust_pwm);
  EXPECT_FALSE(r.overridden);
}

TEST_P(RectifierTest, EngagementSurvivesAnInvalidStep) {
  const CrazyflieCommand hover = pilotCommand(0.0, 0.0, 0.0, kHoverPwm);
  RectifierResult r = step(hover, vehicle({0.0, 0.0, 0.7}, Eigen::Vector3d::Zero()));
  ASSERT_TRUE(status(rect_, r, "box/z_min").engaged);
  r = step(hover, vehicle({kNan, 0.0, 0.7}, Eigen::Vector3d::Zero()));
  ASSERT_FALSE(r.input_valid);
  r = step(hover, vehicle({0.0, 0.0, 0.55}, Eigen::Vector3d::Zero()));
  EXPECT_TRUE(status(rect_, r, "box/z_min").engaged);
  EXPECT_TRUE(status(rect_, r, "box/z_min").active);
}

// ---------------------------------------------------------------------------------------------
// (4) Infeasible: the input limits hold, the barrier rows are relaxed.
// ---------------------------------------------------------------------------------------------

TEST_P(RectifierTest, InfeasibleAtTheWallBrakesAsHardAsTheLimitsAllow) {
  // At the +x face moving out at 5 m/s: ûₓ ≤ −15 m/s², beyond the tilt budget.
  const VehicleState s = vehicle({1.0, 0.0, 0.8}, {5.0, 0.0, 0.0}, 0.0, 0.2);
  const CrazyflieCommand pilot = pilotCommand(0.0, 30.0, 0.3, kHoverPwm);
  const RectifierResult r = step(pilot, s);
  ASSERT_TRUE(r.input_valid);
  EXPECT_EQ(r.qp.status, QpStatus::kRelaxed);
  EXPECT_GT(r.qp.relaxation, 0.0);
  EXPECT_TRUE(r.overridden);
  EXPECT_EQ(limitViolation(r.command, params_), "");
  EXPECT_EQ(r.command.yaw_rate_radps, pilot.yaw_rate_radps);
  // Braking: pitch backwards, at the limit for eq. (6)/(7) (|ûₓ| ≤ g·θ_max is the binding row).
  EXPECT_LT(r.command.pitch_rad, -20.0 * kDeg);
  if (!exact()) {
    EXPECT_NEAR(r.command.pitch_rad, -params_.max_tilt_rad, 1e-6);
  }
  EXPECT_NEAR(r.command.roll_rad, 0.0, 1e-6);
}

TEST_P(RectifierTest, InfeasibleIntoACornerStaysWithinLimits) {
  const VehicleState s = vehicle({1.0, -1.0, 1.0}, {4.0, -4.0, 2.0}, 0.3, 0.3);
  const CrazyflieCommand pilot = pilotCommand(30.0, 30.0, 0.0, 60000.0);
  const RectifierResult r = step(pilot, s);
  EXPECT_EQ(r.qp.status, QpStatus::kRelaxed);
  EXPECT_EQ(limitViolation(r.command, params_), "");
  EXPECT_LT(r.u_hat_mps2.z(), r.u_mps2.z());  // the ceiling still pulls thrust down
}

TEST_P(RectifierTest, InfeasibleFallOntoTheFloorGivesFullThrust) {
  // At the floor falling at 3 m/s: û_z ≥ 48 m/s², beyond the thrust budget; level attitude.
  const VehicleState s = vehicle({0.0, 0.0, 0.6}, {0.0, 0.0, -3.0});
  const CrazyflieCommand pilot = pilotCommand(0.0, 0.0, 0.0, 20000.0);
  RectifierResult r = step(pilot, vehicle({0.0, 0.0, 0.8}, Eigen::Vector3d::Zero()));
  r = step(pilot, s);
  EXPECT_EQ(r.qp.status, QpStatus::kRelaxed);
  EXPECT_EQ(limitViolation(r.command, params_), "");
  EXPECT_GT(r.command.thrust_pwm, 59990.0);
  EXPECT_NEAR(r.command.roll_rad, 0.0, 1e-9);
  EXPECT_NEAR(r.command.pitch_rad, 0.0, 1e-9);
}

TEST_P(RectifierTest, FullThrustFloorRecoveryIsRealisedByTheCommandSent) {
  // Falling onto the floor at 3 m/s (û_z ≥ 48 m/s², relaxed down to the top of the thrust range)
  // while the pilot pitches 30° forward at PWM 50000: only the floor row is violated, so ûₓ = uₓ
  // and û_z is the largest the thrust rows allow. The command actually sent — its angles and the
  // thrust of its PWM, which thrustToPwm() clamps to 60000 — must deliver that û, or the vehicle
  // falls harder than the rectifier planned.
  const CrazyflieCommand pilot = pilotCommand(0.0, 30.0, 0.0, 50000.0);
  RectifierResult r = step(pilot, vehicle({0.0, 0.0, 0.8}, Eigen::Vector3d::Zero()));  // engage
  const VehicleState s = vehicle({0.0, 0.0, 0.6}, {0.0, 0.0, -3.0});
  r = step(pilot, s);
  EXPECT_EQ(r.qp.status, QpStatus::kRelaxed);
  const bool can_saturate = params_.acceleration_map.model == AttitudeModel::kExact &&
                            !params_.acceleration_map.thrust_from_measured_tilt;
  EXPECT_EQ(r.thrust_saturated, can_saturate);
  // Saturation keeps the direction of the thrust vector, so some forward acceleration remains.
  EXPECT_GT(r.u_hat_mps2.x(), can_saturate ? 1.0 : 4.0);
  EXPECT_GT(r.u_hat_mps2.z(), 5.0);
  const AttitudeThrust sent{r.command.roll_rad, r.command.pitch_rad,
                            pwmToThrust(params_.thrust_map, r.command.thrust_pwm)};
  const Eigen::Vector3d delivered =
      params_.acceleration_map.toAcceleration(sent, s.yaw_rad, s.tilt_rad);
  EXPECT_NEAR(delivered.z(), r.u_hat_mps2.z(), 1e-6)
      << "PWM " << r.command.thrust_pwm << ", rectified thrust " << r.rectified.thrust_n << " N";
  EXPECT_NEAR(delivered.x(), r.u_hat_mps2.x(), 1e-6);
}

TEST_P(RectifierTest, AnyFiniteInputGivesACommandWithinLimits) {
  std::mt19937_64 rng(31337 + static_cast<int>(GetParam().model) * 2 + GetParam().measured_tilt);
  std::uniform_real_distribution<double> pos(-3.0, 3.0);
  std::uniform_real_distribution<double> vel(-10.0, 10.0);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, 1.2);
  std::uniform_real_distribution<double> angle(-1.4, 1.4);
  std::uniform_real_distribution<double> pwm(-5000.0, 70000.0);
  int bad_limits = 0, bad_status = 0;
  std::string first;
  for (int i = 0; i < 3000; ++i) {
    if (i % 50 == 0) rect_.reset();
    const VehicleState s = vehicle({pos(rng), pos(rng), pos(rng) + 0.8},
                                   {vel(rng), vel(rng), vel(rng)}, yaw(rng), tilt(rng));
    const CrazyflieCommand pilot{angle(rng), angle(rng), 0.5, pwm(rng)};
    const RectifierResult r = step(pilot, s);
    const std::string v = limitViolation(r.command, params_);
    if (!v.empty() && bad_limits++ == 0) first = v + " for " + describe(pilot, s);
    if (r.qp.status != QpStatus::kOptimal && r.qp.status != QpStatus::kRelaxed) {
      if (bad_status++ == 0)
        first = std::string(toString(r.qp.status)) + " for " + describe(pilot, s);
    }
  }
  EXPECT_EQ(bad_limits, 0) << first;
  EXPECT_EQ(bad_status, 0) << first;
}

TEST_P(RectifierTest, RectifiedIsTheCommandSent) {
  // RectifierResult::rectified is documented as the command's roll, pitch and thrust [N], so its
  // thrust is the thrust of the PWM sent (the status and eq. (21) use it).
  std::mt19937_64 rng(2718 + static_cast<int>(GetParam().model) * 2 + GetParam().measured_tilt);
  std::uniform_real_distribution<double> pos(-1.5, 1.5);
  std::uniform_real_distribution<double> vel(-4.0, 4.0);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  std::uniform_real_distribution<double> tilt(0.0, 0.6);
  std::uniform_real_distribution<double> angle(-0.6, 0.6);
  std::uniform_real_distribution<double> pwm(0.0, 60000.0);
  int mismatches = 0;
  std::string first;
  for (int i = 0; i < 3000; ++i) {
    const VehicleState s = vehicle({pos(rng), pos(rng), pos(rng) + 0.8},
                                   {vel(rng), vel(rng), vel(rng)}, yaw(rng), tilt(rng));
    const CrazyflieCommand pilot{angle(rng), angle(rng), 0.0, pwm(rng)};
    const RectifierResult r = step(pilot, s);
    const double sent_n = pwmToThrust(params_.thrust_map, r.command.thrust_pwm);
    if (r.rectified.roll_rad != r.command.roll_rad ||
        r.rectified.pitch_rad != r.command.pitch_rad ||
        std::abs(r.rectified.thrust_n - sent_n) > 1e-9) {
      if (mismatches++ == 0) {
        std::ostringstream o;
        o << "rectified thrust " << r.rectified.thrust_n << " N, PWM " << r.command.thrust_pwm
          << " sends " << sent_n << " N, for " << describe(pilot, s);
        first = o.str();
      }
    }
  }
  EXPECT_EQ(mismatches, 0) << first;
}

// ---------------------------------------------------------------------------------------------
// (5) Invalid input.
// ---------------------------------------------------------------------------------------------

TEST_P(RectifierTest, InvalidInputGivesLevelHover) {
  const CrazyflieCommand good = pilotCommand(2.0, -1.0, 0.3, 43000.0);
  const VehicleState inside = vehicle({0.1, -0.2, 0.8}, {0.1, 0.0, 0.0}, 0.4, 0.05);
  std::vector<std::pair<CrazyflieCommand, VehicleState>> cases;
  for (double bad : {kNan, kInf, -kInf}) {
    CrazyflieCommand c = good;
    c.roll_rad = bad;
    cases.emplace_back(c, inside);
    c = good;
    c.pitch_rad = bad;
    cases.emplace_back(c, inside);
    c = good;
    c.yaw_rate_radps = bad;
    cases.emplace_back(c, inside);
    c = good;
    c.thrust_pwm = bad;
    cases.emplace_back(c, inside);
    for (int i = 0; i < 3; ++i) {
      VehicleState s = inside;
      s.position_m[i] = bad;
      cases.emplace_back(good, s);
      s = inside;
      s.velocity_mps[i] = bad;
      cases.emplace_back(good, s);
    }
    VehicleState s = inside;
    s.yaw_rad = bad;
    cases.emplace_back(good, s);
    s = inside;
    s.tilt_rad = bad;
    cases.emplace_back(good, s);
  }
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE("case " + std::to_string(i) + ": " + describe(cases[i].first, cases[i].second));
    const RectifierResult r = step(cases[i].first, cases[i].second);
    EXPECT_FALSE(r.input_valid);
    EXPECT_EQ(r.command.roll_rad, 0.0);
    EXPECT_EQ(r.command.pitch_rad, 0.0);
    EXPECT_EQ(r.command.yaw_rate_radps, 0.0);
    EXPECT_NEAR(r.command.thrust_pwm, kHoverPwm, 1e-6);
    EXPECT_NEAR(pwmToThrust(params_.thrust_map, r.command.thrust_pwm), kMass_kg * kGravity_mps2,
                1e-12);
    EXPECT_TRUE(r.u_hat_mps2.allFinite());
    EXPECT_TRUE(std::isfinite(r.rectified.thrust_n));
    // And the next valid step is normal again.
    const RectifierResult ok = step(good, inside);
    EXPECT_TRUE(ok.input_valid);
    EXPECT_EQ(ok.command.thrust_pwm, good.thrust_pwm);
    EXPECT_EQ(ok.command.roll_rad, good.roll_rad);
  }
}

// ---------------------------------------------------------------------------------------------
// (6) PWM range.
// ---------------------------------------------------------------------------------------------

TEST_P(RectifierTest, PilotPwmOutsideTheRangeIsClamped) {
  const VehicleState inside = vehicle({0.0, 0.0, 0.8}, Eigen::Vector3d::Zero(), 0.7, 0.03);
  struct Case {
    double pilot_pwm, expected_pwm;
  };
  for (const Case& c :
       {Case{65000.0, 60000.0}, Case{1e9, 60000.0}, Case{-500.0, 0.0}, Case{-1e9, 0.0}}) {
    SCOPED_TRACE("pilot PWM " + std::to_string(c.pilot_pwm));
    const CrazyflieCommand pilot = pilotCommand(2.0, -1.0, 0.25, c.pilot_pwm);
    const RectifierResult r = step(pilot, inside);
    EXPECT_TRUE(r.input_valid);
    EXPECT_GE(r.command.thrust_pwm, 0.0);
    EXPECT_LE(r.command.thrust_pwm, 60000.0);
    EXPECT_NEAR(r.command.thrust_pwm, c.expected_pwm, 1e-6);
    EXPECT_NEAR(r.command.roll_rad, pilot.roll_rad, 1e-12);
    EXPECT_NEAR(r.command.pitch_rad, pilot.pitch_rad, 1e-12);
    EXPECT_EQ(r.command.yaw_rate_radps, pilot.yaw_rate_radps);
    EXPECT_TRUE(r.overridden);
    EXPECT_NEAR(r.pilot.thrust_n, pwmToThrust(params_.thrust_map, c.expected_pwm), 1e-12);
  }
  // The ends themselves pass untouched.
  for (double end : {0.0, 60000.0}) {
    const RectifierResult r = step(pilotCommand(2.0, -1.0, 0.25, end), inside);
    EXPECT_EQ(r.command.thrust_pwm, end);
    EXPECT_FALSE(r.overridden);
  }
}

// ---------------------------------------------------------------------------------------------
// Warm start: the QP's answer is unique, so a warm-started sequence equals cold solves.
// ---------------------------------------------------------------------------------------------

TEST_P(RectifierTest, WarmStartGivesTheColdAnswer) {
  std::mt19937_64 rng(555);
  std::uniform_real_distribution<double> stick(-30.0, 30.0);
  std::uniform_real_distribution<double> pwm(30000.0, 60000.0);
  Eigen::Vector3d p(0.0, 0.0, 0.8);
  Eigen::Vector3d v(1.2, -0.9, 0.4);
  for (int i = 0; i < 400; ++i) {
    // A trajectory that bounces inside the box, so every face is engaged throughout.
    p += v * 0.01;
    for (int k = 0; k < 3; ++k) {
      const double lo = k == 2 ? 0.65 : -0.95, hi = k == 2 ? 0.95 : 0.95;
      if (p[k] < lo || p[k] > hi) {
        v[k] = -v[k];
        p[k] = std::min(hi, std::max(lo, p[k]));
      }
    }
    const VehicleState s = vehicle(p, v, 0.3, 0.1);
    const CrazyflieCommand pilot = pilotCommand(stick(rng), stick(rng), 0.0, pwm(rng));
    const RectifierResult warm = step(pilot, s);
    Rectifier cold_rect(params_, boxBarriers());
    RectifierResult cold;
    cold_rect.step(pilot, s, 0.0, &cold);
    ASSERT_EQ(warm.qp.status, cold.qp.status) << i;
    EXPECT_LT((warm.u_hat_mps2 - cold.u_hat_mps2).norm(), 1e-9) << i;
    EXPECT_NEAR(warm.command.thrust_pwm, cold.command.thrust_pwm, 1e-6) << i;
    if (::testing::Test::HasFailure()) break;
  }
}

// ---------------------------------------------------------------------------------------------
// (7) Parameters.
// ---------------------------------------------------------------------------------------------

bool hasError(const std::vector<std::string>& errors, const std::string& key) {
  for (const std::string& e : errors) {
    if (e.find(key) != std::string::npos) return true;
  }
  return false;
}

std::string joined(const std::vector<std::string>& errors) {
  std::string s;
  for (const std::string& e : errors) s += "\n  " + e;
  return s;
}

TEST(RectifierParams, CrazyflieParamsAreValid) {
  for (const Config& c : kAllConfigs) {
    const std::vector<std::string> errors =
        test::crazyflieRectifier(c.model, c.measured_tilt).validate();
    EXPECT_TRUE(errors.empty()) << joined(errors);
  }
}

TEST(RectifierParams, ZeroStructIsRejectedWithNamedKeys) {
  const std::vector<std::string> errors = RectifierParams{}.validate();
  EXPECT_GE(errors.size(), 3u) << joined(errors);
  EXPECT_TRUE(hasError(errors, "mass_kg")) << joined(errors);
  EXPECT_TRUE(hasError(errors, "max_tilt")) << joined(errors);
  EXPECT_TRUE(hasError(errors, "thrust_map.")) << joined(errors);
  for (const std::string& e : errors) EXPECT_NE(e.find(": "), std::string::npos) << e;
}

TEST(RectifierParams, EachBadFieldIsReported) {
  struct Case {
    std::string what;
    std::string key;
    std::function<void(RectifierParams*)> breakIt;
  };
  const std::vector<Case> cases = {
      {"mass 0", "mass_kg", [](RectifierParams* p) { p->acceleration_map.mass_kg = 0.0; }},
      {"mass < 0", "mass_kg", [](RectifierParams* p) { p->acceleration_map.mass_kg = -0.033; }},
      {"mass NaN", "mass_kg", [](RectifierParams* p) { p->acceleration_map.mass_kg = kNan; }},
      {"mass Inf", "mass_kg", [](RectifierParams* p) { p->acceleration_map.mass_kg = kInf; }},
      {"compensated tilt 0", "max_compensated_tilt",
       [](RectifierParams* p) { p->acceleration_map.max_compensated_tilt_rad = 0.0; }},
      {"compensated tilt 90°", "max_compensated_tilt",
       [](RectifierParams* p) { p->acceleration_map.max_compensated_tilt_rad = M_PI / 2; }},
      {"compensated tilt NaN", "max_compensated_tilt",
       [](RectifierParams* p) { p->acceleration_map.max_compensated_tilt_rad = kNan; }},
      {"tilt 0", "max_tilt", [](RectifierParams* p) { p->max_tilt_rad = 0.0; }},
      {"tilt < 0", "max_tilt", [](RectifierParams* p) { p->max_tilt_rad = -0.1; }},
      {"tilt 61°", "max_tilt", [](RectifierParams* p) { p->max_tilt_rad = 61.0 * kDeg; }},
      {"tilt NaN", "max_tilt", [](RectifierParams* p) { p->max_tilt_rad = kNan; }},
      {"weight 0", "qp_weight", [](RectifierParams* p) { p->qp_weight.y() = 0.0; }},
      {"weight < 0", "qp_weight", [](RectifierParams* p) { p->qp_weight.x() = -1.0; }},
      {"weight NaN", "qp_weight", [](RectifierParams* p) { p->qp_weight.z() = kNan; }},
      {"weight [1e300, 1e-300, 1]", "qp_weight",
       [](RectifierParams* p) { p->qp_weight = Eigen::Vector3d(1e300, 1e-300, 1.0); }},
      {"weight ratio 1e4", "qp_weight",
       [](RectifierParams* p) { p->qp_weight = Eigen::Vector3d(10.0, 1e-3, 1.0); }},
      {"weight 1e4", "qp_weight",
       [](RectifierParams* p) { p->qp_weight = Eigen::Vector3d::Constant(1e4); }},
      {"iterations 0", "qp.max_iterations", [](RectifierParams* p) { p->qp.max_iterations = 0; }},
      {"feasibility tol < 0", "qp.feasibility_tolerance",
       [](RectifierParams* p) { p->qp.feasibility_tolerance = -1e-9; }},
      {"feasibility tol NaN", "qp.feasibility_tolerance",
       [](RectifierParams* p) { p->qp.feasibility_tolerance = kNan; }},
      {"feasibility tol huge", "qp.feasibility_tolerance",
       [](RectifierParams* p) { p->qp.feasibility_tolerance = 0.1; }},
      {"relaxation tol 0", "qp.relaxation_tolerance",
       [](RectifierParams* p) { p->qp.relaxation_tolerance = 0.0; }},
      {"relaxation tol Inf", "qp.relaxation_tolerance",
       [](RectifierParams* p) { p->qp.relaxation_tolerance = kInf; }},
      {"c2 NaN", "thrust_map.c2_n_per_pwm2",
       [](RectifierParams* p) { p->thrust_map.c2_n_per_pwm2 = kNan; }},
      {"rotors 0", "thrust_map.num_rotors",
       [](RectifierParams* p) { p->thrust_map.num_rotors = 0; }},
      {"PWM max > 65535", "thrust_map.pwm_max",
       [](RectifierParams* p) { p->thrust_map.pwm_max = 70000.0; }},
      {"PWM min < 0", "thrust_map.pwm_min",
       [](RectifierParams* p) { p->thrust_map.pwm_min = -1.0; }},
      {"PWM min lifts the vehicle", "thrust_map.pwm_min",
       [](RectifierParams* p) { p->thrust_map.pwm_min = 50000.0; }},
  };
  for (const Case& c : cases) {
    RectifierParams p = test::crazyflieRectifier(AttitudeModel::kExact, true);
    c.breakIt(&p);
    const std::vector<std::string> errors = p.validate();
    EXPECT_TRUE(hasError(errors, c.key)) << c.what << ": expected " << c.key << joined(errors);
  }
}

TEST(RectifierParams, VehicleThatCannotHoverAtMaxTiltIsRejected) {
  // F(60000)·cos²30° = 0.4176 N: holds 0.040 kg (0.392 N), not 0.045 kg (0.441 N).
  RectifierParams p = test::crazyflieRectifier(AttitudeModel::kSmallAngle, false);
  p.acceleration_map.mass_kg = 0.040;
  EXPECT_TRUE(p.validate().empty()) << joined(p.validate());
  p.acceleration_map.mass_kg = 0.045;
  std::vector<std::string> errors = p.validate();
  ASSERT_EQ(errors.size(), 1u) << joined(errors);
  EXPECT_TRUE(hasError(errors, "pwm_max")) << joined(errors);

  // At 0.033 kg: 35° is fine (0.3736 N ≥ 0.3237 N), 45° is not (0.2784 N).
  p = test::crazyflieRectifier(AttitudeModel::kExact, false);
  p.max_tilt_rad = 35.0 * kDeg;
  EXPECT_TRUE(p.validate().empty()) << joined(p.validate());
  p.max_tilt_rad = 45.0 * kDeg;
  errors = p.validate();
  ASSERT_EQ(errors.size(), 1u) << joined(errors);
  EXPECT_TRUE(hasError(errors, "pwm_max")) << joined(errors);
}

// ---------------------------------------------------------------------------------------------
// The commanded tilt never exceeds the configured limit.
// ---------------------------------------------------------------------------------------------

TEST(RectifierTiltLimit, FullStickIntoAWallAtSpeedNeverCommandsMoreThanMaxTilt) {
  // Exact model, 2.5 m/s towards the +x face with full forward stick: the QP's braking answer
  // sits on the pitch row, which alone allows 33.7°; the command must stop at 30°.
  for (bool measured_tilt : {true, false}) {
    RectifierParams p = test::crazyflieRectifier(AttitudeModel::kExact, measured_tilt);
    p.attitude_lag_compensation_s = 0.0;
    Rectifier rect(p, boxBarriers());
    RectifierResult r;
    rect.step(pilotCommand(0.0, 30.0, 0.0, kHoverPwm), vehicle({0.5, 0.0, 0.8}, {2.5, 0, 0}), 0.0,
              &r);
    EXPECT_TRUE(r.overridden);
    EXPECT_TRUE(r.tilt_clamped);
    EXPECT_NEAR(r.command.pitch_rad, -p.max_tilt_rad, 1e-12) << "measured tilt " << measured_tilt;
    EXPECT_LE(std::fabs(r.command.roll_rad), p.max_tilt_rad);
    // û is what the clamped command gives.
    const Eigen::Vector3d a = p.acceleration_map.toAcceleration(r.rectified, 0.0, 0.0);
    EXPECT_LT((a - r.u_hat_mps2).norm(), 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------
// BarrierModelKind::kBraking.
// ---------------------------------------------------------------------------------------------

RectifierParams brakingParams() {
  return test::crazyflieRectifier(AttitudeModel::kExact, true, BarrierModelKind::kBraking);
}

TEST(RectifierBraking, SafePilotPassesBitForBit) {
  Rectifier rect(brakingParams(), boxBarriers());
  RectifierResult r;
  const CrazyflieCommand pilot = pilotCommand(3.0, -4.0, 0.2, kHoverPwm);
  rect.step(pilot, vehicle({0.0, 0.1, 0.8}, {0.2, -0.1, 0.0}), 0.0, &r);
  EXPECT_FALSE(r.overridden);
  EXPECT_EQ(r.command.roll_rad, pilot.roll_rad);
  EXPECT_EQ(r.command.pitch_rad, pilot.pitch_rad);
  EXPECT_EQ(r.command.thrust_pwm, pilot.thrust_pwm);
}

TEST(RectifierBraking, BrakesBeforeTheWallWithinTheBudgetAndReportsTheHorizon) {
  const RectifierParams p = brakingParams();
  Rectifier rect(p, boxBarriers());
  RectifierResult r;
  rect.step(pilotCommand(0.0, 20.0, 0.0, kHoverPwm), vehicle({0.5, 0.0, 0.8}, {1.2, 0, 0}), 0.0,
            &r);
  EXPECT_TRUE(r.overridden);
  EXPECT_EQ(r.qp.status, QpStatus::kOptimal);
  EXPECT_LT(r.u_hat_mps2.x(), 0.0);  // braking
  EXPECT_FALSE(r.tilt_clamped);
  EXPECT_DOUBLE_EQ(r.prediction_horizon_xy_s, p.braking.horizontalDelayS());
  EXPECT_DOUBLE_EQ(r.prediction_horizon_z_s, p.braking.verticalDelayS());
  // No command sent yet: the prediction is constant velocity over the horizon.
  EXPECT_NEAR(r.predicted_position_m.x(), 0.5 + 1.2 * p.braking.horizontalDelayS(), 1e-12);
}

TEST(RectifierBraking, TheCommandsInFlightMoveThePrediction) {
  const RectifierParams p = brakingParams();
  Rectifier rect(p, boxBarriers());
  RectifierResult r;
  const VehicleState s = vehicle({0.0, 0.0, 0.8}, Eigen::Vector3d::Zero());
  const CrazyflieCommand push = pilotCommand(0.0, 20.0, 0.0, kHoverPwm);
  // Ten commands sent at 0.00..0.09 s, each held 0.01 s; at t = 0.10 all of them are still in
  // flight (D = 0.15 s) and act over the last 0.10 s of the horizon.
  double dv = 0.0, dp = 0.0;
  const double d = p.braking.horizontalDelayS();
  ASSERT_GT(d, 0.1);
  for (int k = 0; k < 10; ++k) {
    rect.step(push, s, 0.01 * k, &r);
    const double a = r.u_hat_mps2.x();
    const double tau0 = d - 0.1 + 0.01 * k;  // when it starts acting, from the window's start
    dv += a * 0.01;
    dp += 0.5 * a * ((d - tau0) * (d - tau0) - (d - tau0 - 0.01) * (d - tau0 - 0.01));
  }
  rect.step(push, s, 0.1, &r);
  EXPECT_GT(dv, 0.2);  // 20° of pitch, partly limited by the first-order rate
  EXPECT_NEAR(r.predicted_velocity_mps.x(), dv, 1e-12);
  EXPECT_NEAR(r.predicted_position_m.x(), dp, 1e-12);
}

TEST(RectifierBraking, TheTubeGetsASpeedLimitFromItsRadiusTheTiltAndTheDelay) {
  const RectifierParams p = brakingParams();
  Rectifier rect(p, test::scenarioBarriers("tube", false));
  ASSERT_EQ(rect.barriers().size(), 5u);
  const NamedBarrier& limit = rect.barriers().back();
  EXPECT_EQ(limit.name, "tube/outer/speed_limit");
  EXPECT_EQ(limit.barrier.shape, BarrierShape::kHorizontalSpeed);
  // min(√((g tan 30° − 0.6 g tan 30°)·0.8), 0.1·0.8/0.15) = min(1.35, 0.533).
  const double a_max = kGravity_mps2 * std::tan(30.0 * kDeg);
  EXPECT_NEAR(std::sqrt(0.4 * a_max * 0.8), 1.346, 1e-3);
  EXPECT_NEAR(limit.barrier.max_speed_mps, 0.1 * 0.8 / 0.15, 1e-12);
  // The paper's model adds nothing.
  Rectifier paper(test::crazyflieRectifier(AttitudeModel::kExact, true),
                  test::scenarioBarriers("tube"));
  EXPECT_EQ(paper.barriers().size(), 5u);  // tube (4) + its hand-set speed limit
  EXPECT_EQ(paper.barriers().back().name, "speed_limit");
}

/// A vehicle 15 % heavier than configured hovers at the rectifier's hover command but sinks at
/// g·(1 − 1/1.15) = 1.28 m/s² from 0.8 m: the estimator's view of it at `t`.
constexpr double kHeavySink_mps2 = kGravity_mps2 * (1.0 - 1.0 / 1.15);
VehicleState heavyVehicleSinking(double t) {
  return vehicle({0.0, 0.0, 0.8 - 0.5 * kHeavySink_mps2 * t * t}, {0.0, 0.0, -kHeavySink_mps2 * t});
}

TEST(RectifierBraking, TheObserverLearnsAConstantVerticalError) {
  // The heavy vehicle sinking: watch d̂_z converge. (Faces 100 m away, so that no barrier changes
  // the hover command.)
  RectifierParams p = brakingParams();
  Rectifier rect(p, hugeBoxBarriers());
  RectifierResult r;
  const CrazyflieCommand hover = pilotCommand(0.0, 0.0, 0.0, kHoverPwm);
  for (int k = 0; k <= 600; ++k) {
    const double t = 0.01 * k;
    rect.step(hover, heavyVehicleSinking(t), t, &r);
    ASSERT_FALSE(r.overridden) << t;
  }
  // T = 1 s, 6 s of data: e^−6 of the error is left.
  EXPECT_NEAR(r.disturbance_mps2.z(), -kHeavySink_mps2, 0.01 * kHeavySink_mps2);
  EXPECT_NEAR(r.disturbance_mps2.x(), 0.0, 1e-9);
  // Without the observer the bias stays zero.
  p.braking.observer.time_constant_s = 0.0;
  Rectifier off(p, hugeBoxBarriers());
  for (int k = 0; k <= 100; ++k) {
    off.step(hover, vehicle({0.0, 0.0, 0.8}, {0.0, 0.0, -kHeavySink_mps2 * 0.01 * k}), 0.01 * k,
             &r);
  }
  EXPECT_EQ(r.disturbance_mps2.z(), 0.0);
}

TEST(RectifierBraking, TheObserverDoesNotLearnFromACoastingState) {
  // The same sinking vehicle, but every state from t = 3 s is a coast on the model (no pose):
  // d̂ stays where the measured states left it, and when poses come back it does not difference
  // the velocity after the gap against the one before it.
  Rectifier rect(brakingParams(), hugeBoxBarriers());
  RectifierResult r;
  const CrazyflieCommand hover = pilotCommand(0.0, 0.0, 0.0, kHoverPwm);
  for (int k = 0; k <= 300; ++k) rect.step(hover, heavyVehicleSinking(0.01 * k), 0.01 * k, &r);
  const Eigen::Vector3d before = r.disturbance_mps2;
  for (int k = 301; k <= 350; ++k) {
    VehicleState coast = vehicle({0.0, 0.0, 0.0}, {0.0, 0.0, 5.0 * k});  // nonsense on purpose
    coast.coasting = true;
    rect.step(hover, coast, 0.01 * k, &r);
    ASSERT_EQ(r.disturbance_mps2, before) << k;
  }
  rect.step(hover, heavyVehicleSinking(3.51), 3.51, &r);
  EXPECT_EQ(r.disturbance_mps2, before);  // the first measured state only restarts it
}

TEST(RectifierBraking, AnUncertainPositionKeepsTheVehicleThatMuchFurtherInside) {
  // 0.1 m inside a wall, at rest, pushing at it: the braking curve lets it approach; with a
  // 0.15 m margin the wall is judged 0.05 m behind the vehicle, so it is pushed back. Every
  // position barrier is judged the margin further in (floor and ceiling too: 0.05 m left).
  Rectifier rect(brakingParams(), boxBarriers());
  RectifierResult exact, uncertain;
  VehicleState s = vehicle({0.9, 0.0, 0.8}, {0.0, 0.0, 0.0});
  const CrazyflieCommand push = pilotCommand(0.0, 5.0, 0.0, kHoverPwm);
  rect.step(push, s, 0.0, &exact);
  EXPECT_GT(exact.u_hat_mps2.x(), 0.0);
  Rectifier again(brakingParams(), boxBarriers());
  s.barrier_margin_m = 0.15;
  again.step(push, s, 0.0, &uncertain);
  EXPECT_EQ(uncertain.qp.status, QpStatus::kOptimal);
  EXPECT_LT(uncertain.u_hat_mps2.x(), 0.0);
  for (int i = 0; i < uncertain.num_barriers; ++i) {
    EXPECT_NEAR(uncertain.barriers[i].h_m, exact.barriers[i].h_m - 0.15, 1e-12) << i;
    EXPECT_TRUE(uncertain.barriers[i].engaged) << i;  // engaged by where it is, not by the margin
  }
}

TEST(RectifierBraking, ResetForgetsTheCommandsAndTheBias) {
  Rectifier rect(brakingParams(), boxBarriers());
  RectifierResult first, again;
  const VehicleState s = vehicle({0.0, 0.0, 0.8}, {0.3, 0.0, 0.0});
  const CrazyflieCommand push = pilotCommand(0.0, 20.0, 0.0, kHoverPwm);
  rect.step(push, s, 0.0, &first);
  for (int k = 1; k < 50; ++k) rect.step(push, s, 0.01 * k, &again);
  rect.reset();
  rect.step(push, s, 1.0, &again);
  EXPECT_EQ(again.predicted_position_m, first.predicted_position_m);
  EXPECT_EQ(again.disturbance_mps2, first.disturbance_mps2);
  EXPECT_EQ(again.command.pitch_rad, first.command.pitch_rad);
}

TEST(RectifierParams, BrakingParamsAreValidatedWithNamedKeys) {
  struct Case {
    std::string key;
    std::function<void(BrakingModelParams*)> breakIt;
  };
  const std::vector<Case> cases = {
      {"vehicle.attitude_time_constant_s",
       [](BrakingModelParams* b) { b->attitude_time_constant_s = 0.0; }},
      {"vehicle.motor_time_constant_s",
       [](BrakingModelParams* b) { b->motor_time_constant_s = kNan; }},
      {"rectifier.radio_latency_s", [](BrakingModelParams* b) { b->radio_latency_s = 0.5; }},
      {"horizontal_budget_fraction",
       [](BrakingModelParams* b) { b->horizontal_budget_fraction = 1.0; }},
      {"vertical_budget_fraction",
       [](BrakingModelParams* b) { b->vertical_budget_fraction = 0.0; }},
      {"horizontal_wall_gain_per_s",
       [](BrakingModelParams* b) { b->horizontal_wall_gain_per_s = 0.0; }},
      {"horizontal_rate_per_s", [](BrakingModelParams* b) { b->horizontal_rate_per_s = 1e300; }},
      {"vertical_wall_gain_per_s",
       [](BrakingModelParams* b) { b->vertical_wall_gain_per_s = -1.0; }},
      {"vertical_rate_per_s", [](BrakingModelParams* b) { b->vertical_rate_per_s = kInf; }},
      {"disturbance_time_constant_s",
       [](BrakingModelParams* b) { b->observer.time_constant_s = 0.01; }},
      {"max_disturbance_mps2", [](BrakingModelParams* b) { b->observer.max_mps2 = 9.81; }},
  };
  EXPECT_TRUE(brakingParams().validate().empty()) << joined(brakingParams().validate());
  for (const Case& c : cases) {
    RectifierParams p = brakingParams();
    c.breakIt(&p.braking);
    EXPECT_TRUE(hasError(p.validate(), c.key)) << c.key << joined(p.validate());
    // The paper's model does not use them.
    p.barrier_model = BarrierModelKind::kPaperEcbf;
    EXPECT_TRUE(p.validate().empty()) << c.key << joined(p.validate());
  }
}

}  // namespace
}  // namespace cbf_teleop
