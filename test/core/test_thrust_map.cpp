// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/thrust_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace cbf_teleop {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Eq. (13) with crazyflie_ros' PWM range.
ThrustMapParams paperParams() {
  ThrustMapParams p;
  p.c2_n_per_pwm2 = 2.130295e-11;
  p.c1_n_per_pwm = 1.032633e-6;
  p.c0_n = 5.484560e-4;
  p.num_rotors = 4;
  p.pwm_min = 0.0;
  p.pwm_max = 60000.0;
  return p;
}

bool contains(const std::vector<std::string>& errors, const std::string& message) {
  return std::find(errors.begin(), errors.end(), message) != errors.end();
}

bool hasKey(const std::vector<std::string>& errors, const std::string& key) {
  return std::any_of(errors.begin(), errors.end(),
                     [&](const std::string& e) { return e.rfind(key + ": ", 0) == 0; });
}

TEST(ThrustMap, PaperCoefficientsAreValid) { EXPECT_TRUE(paperParams().validate().empty()); }

// The map the package ships (the simulator's, the test fixtures') is the paper's, written out
// above independently of it.
TEST(ThrustMap, Crazyflie2MapIsThePapers) {
  const ThrustMapParams shipped = crazyflie2ThrustMap(), paper = paperParams();
  EXPECT_EQ(shipped.c2_n_per_pwm2, paper.c2_n_per_pwm2);
  EXPECT_EQ(shipped.c1_n_per_pwm, paper.c1_n_per_pwm);
  EXPECT_EQ(shipped.c0_n, paper.c0_n);
  EXPECT_EQ(shipped.num_rotors, paper.num_rotors);
  EXPECT_EQ(shipped.pwm_min, paper.pwm_min);
  EXPECT_EQ(shipped.pwm_max, paper.pwm_max);
}

TEST(ThrustMap, KnownValues) {
  const ThrustMapParams p = paperParams();
  EXPECT_DOUBLE_EQ(pwmToThrust(p, 0.0), 4 * 5.484560e-4);
  const double at_max = 4 * (2.130295e-11 * 36e8 + 1.032633e-6 * 6e4 + 5.484560e-4);
  EXPECT_NEAR(pwmToThrust(p, 60000.0), at_max, 1e-15);
  EXPECT_NEAR(at_max, 0.5567882, 1e-7);
  // Hover of a 0.033 kg Crazyflie: 4·F_i(PWM) = m·g at PWM ≈ 41,799.5.
  const double hover_n = 0.033 * 9.81;
  const double hover_pwm = thrustToPwm(p, hover_n);
  EXPECT_NEAR(hover_pwm, 41800.0, 5.0);
  EXPECT_NEAR(hover_pwm, 41799.5089, 1e-3);
  EXPECT_NEAR(pwmToThrust(p, hover_pwm), hover_n, 1e-15);
}

TEST(ThrustMap, StrictlyIncreasingOverTheRange) {
  const ThrustMapParams p = paperParams();
  double previous = pwmToThrust(p, 0.0);
  for (int pwm = 1; pwm <= 60000; ++pwm) {
    const double f = pwmToThrust(p, pwm);
    ASSERT_GT(f, previous) << pwm;
    previous = f;
  }
}

TEST(ThrustMap, InverseRoundTripsOverTheWholeRange) {
  const ThrustMapParams p = paperParams();
  double worst = 0.0;
  for (int i = 0; i <= 60000; ++i) {
    const double pwm = i + 0.25 * (i % 4);  // Off-integer values too, ends included.
    if (pwm > p.pwm_max) continue;
    worst = std::max(worst, std::fabs(thrustToPwm(p, pwmToThrust(p, pwm)) - pwm));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(thrustToPwm(p, pwmToThrust(p, 0.0)), 0.0);
  EXPECT_EQ(thrustToPwm(p, pwmToThrust(p, 60000.0)), 60000.0);
}

TEST(ThrustMap, ClampsPwmAndThrust) {
  const ThrustMapParams p = paperParams();
  EXPECT_EQ(pwmToThrust(p, -5000.0), pwmToThrust(p, 0.0));
  EXPECT_EQ(pwmToThrust(p, 65535.0), pwmToThrust(p, 60000.0));
  EXPECT_EQ(thrustToPwm(p, 0.0), 0.0);  // Below the map's minimum 4·c0.
  EXPECT_EQ(thrustToPwm(p, -1.0), 0.0);
  EXPECT_EQ(thrustToPwm(p, 1.0), 60000.0);  // Above the map's maximum 0.557 N.
  // With a raised floor the clamp follows pwm_min.
  ThrustMapParams raised = p;
  raised.pwm_min = 10000.0;
  EXPECT_EQ(pwmToThrust(raised, 0.0), pwmToThrust(p, 10000.0));
  EXPECT_EQ(thrustToPwm(raised, 0.0), 10000.0);
}

TEST(ThrustMap, NonFiniteInputs) {
  const ThrustMapParams p = paperParams();
  EXPECT_EQ(pwmToThrust(p, kNaN), pwmToThrust(p, 0.0));
  EXPECT_EQ(pwmToThrust(p, kInf), pwmToThrust(p, 60000.0));
  EXPECT_EQ(pwmToThrust(p, -kInf), pwmToThrust(p, 0.0));
  EXPECT_EQ(thrustToPwm(p, kNaN), 0.0);
  EXPECT_EQ(thrustToPwm(p, kInf), 60000.0);
  EXPECT_EQ(thrustToPwm(p, -kInf), 0.0);
  ThrustMapParams raised = p;
  raised.pwm_min = 1000.0;
  EXPECT_EQ(thrustToPwm(raised, kNaN), 1000.0);
  EXPECT_EQ(pwmToThrust(raised, kNaN), pwmToThrust(p, 1000.0));
}

// The textbook root (−c1 + √(c1² + 4·c2·Δ))/(2·c2) subtracts two nearly equal numbers when
// 4·c2·Δ ≪ c1²; the form used, 2Δ/(c1 + √D), adds them.
TEST(ThrustMap, StableInverseForNearlyLinearMap) {
  ThrustMapParams p = paperParams();
  p.c2_n_per_pwm2 = 1e-30;
  ASSERT_TRUE(p.validate().empty());
  const double pwm = 30000.0;
  const double thrust = pwmToThrust(p, pwm);
  EXPECT_NEAR(thrustToPwm(p, thrust), pwm, 1e-9);

  const double c2 = p.c2_n_per_pwm2, c1 = p.c1_n_per_pwm;
  const double delta = thrust / p.num_rotors - p.c0_n;
  const double naive = (-c1 + std::sqrt(c1 * c1 + 4.0 * c2 * delta)) / (2.0 * c2);
  EXPECT_GT(std::fabs(naive - pwm), 1000.0) << "naive root " << naive;  // It gives 0 here.

  // Linear map (c2 = 0): the stable form is exactly Δ/c1.
  p.c2_n_per_pwm2 = 0.0;
  ASSERT_TRUE(p.validate().empty());
  EXPECT_NEAR(thrustToPwm(p, pwmToThrust(p, pwm)), pwm, 1e-9);
}

TEST(ThrustMap, OtherValidShapesInvertAccurately) {
  // Concave (c2 < 0, still increasing up to pwm_max) and a dip below c0 before pwm_min (c1 < 0).
  ThrustMapParams concave = paperParams();
  concave.c2_n_per_pwm2 = -5e-12;
  ThrustMapParams dip = paperParams();
  dip.c1_n_per_pwm = -2e-7;
  dip.pwm_min = 6000.0;  // Slope 2·c2·6000 + c1 = 5.6e-8 > 0.
  for (const ThrustMapParams& p : {concave, dip}) {
    ASSERT_TRUE(p.validate().empty());
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> pwm(p.pwm_min, p.pwm_max);
    for (int k = 0; k < 10000; ++k) {
      const double x = pwm(rng);
      EXPECT_NEAR(thrustToPwm(p, pwmToThrust(p, x)), x, 1e-9);
    }
  }
}

TEST(ThrustMap, ValidateNamesTheKeyAndRule) {
  ThrustMapParams p = paperParams();
  p.pwm_max = p.pwm_min;
  EXPECT_TRUE(contains(p.validate(), "pwm_max: must be greater than pwm_min"));

  p = paperParams();
  p.c2_n_per_pwm2 = kNaN;
  EXPECT_TRUE(contains(p.validate(), "c2_n_per_pwm2: must be a finite number"));
  p = paperParams();
  p.c1_n_per_pwm = kInf;
  EXPECT_TRUE(contains(p.validate(), "c1_n_per_pwm: must be a finite number"));
  p = paperParams();
  p.c0_n = -kInf;
  EXPECT_TRUE(contains(p.validate(), "c0_n: must be a finite number"));
  p = paperParams();
  p.num_rotors = 0;
  EXPECT_TRUE(contains(p.validate(), "num_rotors: must be at least 1"));
  p = paperParams();
  p.pwm_min = -1.0;
  EXPECT_TRUE(contains(p.validate(), "pwm_min: must be at least 0"));
  p = paperParams();
  p.pwm_min = kNaN;
  EXPECT_TRUE(contains(p.validate(), "pwm_min: must be at least 0"));
  p = paperParams();
  p.pwm_max = 70000.0;
  EXPECT_TRUE(contains(p.validate(), "pwm_max: must be at most 60000 (crazyflie_server's clamp)"));
  p = paperParams();
  p.pwm_max = kInf;
  EXPECT_TRUE(contains(p.validate(), "pwm_max: must be at most 60000 (crazyflie_server's clamp)"));

  // Decreasing somewhere in the range (concave, peak inside it).
  p = paperParams();
  p.c2_n_per_pwm2 = -2e-11;  // Slope 2·c2·60000 + c1 < 0.
  std::vector<std::string> errors = p.validate();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_TRUE(hasKey(errors, "c1_n_per_pwm"));
  EXPECT_NE(errors[0].find("strictly increasing"), std::string::npos);
  // Decreasing at pwm_min (c1 < 0, c2 > 0, vertex inside the range).
  p = paperParams();
  p.c1_n_per_pwm = -1e-6;
  errors = p.validate();
  EXPECT_TRUE(hasKey(errors, "c1_n_per_pwm"));
  // A flat map is not strictly increasing.
  p = paperParams();
  p.c2_n_per_pwm2 = 0.0;
  p.c1_n_per_pwm = 0.0;
  EXPECT_TRUE(hasKey(p.validate(), "c1_n_per_pwm"));
  // Negative thrust at pwm_min.
  p = paperParams();
  p.c0_n = -1e-3;
  errors = p.validate();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_TRUE(hasKey(errors, "c0_n"));
  EXPECT_NE(errors[0].find("non-negative"), std::string::npos);
  // Zero thrust at pwm_min is allowed.
  p = paperParams();
  p.c0_n = 0.0;
  EXPECT_TRUE(p.validate().empty());
}

TEST(ThrustMap, ValidateReportsAllErrorsAtOnce) {
  ThrustMapParams p;
  p.c2_n_per_pwm2 = kNaN;
  p.c1_n_per_pwm = kInf;
  p.c0_n = kNaN;
  p.num_rotors = -2;
  p.pwm_min = -10.0;
  p.pwm_max = 70000.0;
  const std::vector<std::string> errors = p.validate();
  for (const char* message :
       {"c2_n_per_pwm2: must be a finite number", "c1_n_per_pwm: must be a finite number",
        "c0_n: must be a finite number", "num_rotors: must be at least 1",
        "pwm_min: must be at least 0",
        "pwm_max: must be at most 60000 (crazyflie_server's clamp)"}) {
    EXPECT_TRUE(contains(errors, message)) << message;
  }
  EXPECT_EQ(errors.size(), 6u);
  for (const std::string& e : errors) EXPECT_NE(e.find(": "), std::string::npos) << e;

  // The default-constructed struct (all zero) is invalid, with reasons.
  const std::vector<std::string> unset = ThrustMapParams{}.validate();
  EXPECT_TRUE(contains(unset, "pwm_max: must be greater than pwm_min"));

  // Finite coefficients with a bad range and a bad shape: range errors and rotor count at once.
  p = paperParams();
  p.num_rotors = 0;
  p.pwm_min = 5000.0;
  p.pwm_max = 4000.0;
  const std::vector<std::string> two = p.validate();
  EXPECT_TRUE(contains(two, "num_rotors: must be at least 1"));
  EXPECT_TRUE(contains(two, "pwm_max: must be greater than pwm_min"));
  EXPECT_EQ(two.size(), 2u);
}

}  // namespace
}  // namespace cbf_teleop
