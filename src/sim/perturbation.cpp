// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/perturbation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/sim/random.h"

namespace cbf_teleop {
namespace {

constexpr double kPhysicsStepMs = 1.0;  // crazyflie2SimParams()'s step: mocap periods in it.

bool in(double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; }

void check(bool ok, const char* rule, std::vector<std::string>* e) {
  if (!ok) e->emplace_back(rule);
}

double uniform(std::mt19937_64* rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}

}  // namespace

std::vector<std::string> Perturbation::validate() const {
  std::vector<std::string> e;
  check(in(mocap_latency_s, 0.0, 0.1), "mocap_latency_s: must be in [0, 0.1]", &e);
  check(in(mocap_rate_hz, 20.0, 1000.0), "mocap_rate_hz: must be in [20, 1000]", &e);
  check(in(pose_dropout_fraction, 0.0, 0.5), "pose_dropout_fraction: must be in [0, 0.5]", &e);
  check(in(radio_latency_s, 0.0, 0.1), "radio_latency_s: must be in [0, 0.1]", &e);
  check(in(latency_config_error_s, -0.05, 0.05), "latency_config_error_s: must be in [-0.05, 0.05]",
        &e);
  check(in(mass_scale, 0.5, 1.5), "mass_scale: must be in [0.5, 1.5]", &e);
  check(in(thrust_scale, 0.5, 1.5), "thrust_scale: must be in [0.5, 1.5]", &e);
  check(in(motor_lag_scale, 0.25, 4.0), "motor_lag_scale: must be in [0.25, 4]", &e);
  check(in(attitude_time_scale, 0.5, 2.0), "attitude_time_scale: must be in [0.5, 2]", &e);
  check(trim_rad.allFinite() && trim_rad.cwiseAbs().maxCoeff() <= 5.0 * kDegToRad,
        "trim_rad: each component must be in [-5 deg, 5 deg]", &e);
  check(wind_mps2.allFinite() && wind_mps2.norm() <= 2.0, "wind_mps2: norm must be <= 2", &e);
  check(in(mocap_noise_m, 0.0, 0.02), "mocap_noise_m: must be in [0, 0.02]", &e);
  return e;
}

std::string Perturbation::format() const {
  char text[512];
  std::snprintf(text, sizeof(text),
                "mocap %.1f ms %.0f Hz dropout %.1f %% noise %.1f mm, radio %.1f ms, configured "
                "latency %+.1f ms off, mass x%.3f, thrust x%.3f, motor lag x%.2f, attitude "
                "time x%.2f, trim (%+.2f, %+.2f) deg, wind (%+.2f, %+.2f) m/s^2",
                1e3 * mocap_latency_s, mocap_rate_hz, 100.0 * pose_dropout_fraction,
                1e3 * mocap_noise_m, 1e3 * radio_latency_s, 1e3 * latency_config_error_s,
                mass_scale, thrust_scale, motor_lag_scale, attitude_time_scale,
                trim_rad.x() / kDegToRad, trim_rad.y() / kDegToRad, wind_mps2.x(), wind_mps2.y());
  return text;
}

PerturbationRanges safetyEnvelopeRanges() {
  PerturbationRanges r;
  r.mocap_latency_max_s = 0.060;
  r.mocap_rate_min_hz = 50.0;
  r.mocap_rate_max_hz = 1000.0 / 3.0;
  r.pose_dropout_max = 0.20;
  r.radio_latency_max_s = 0.020;
  r.latency_config_error_max_s = 0.010;
  r.mass_error_max = 0.15;
  r.thrust_error_max = 0.15;
  r.motor_lag_scale_max = 2.0;
  r.attitude_time_error_max = 0.30;
  r.trim_max_rad = 2.0 * kDegToRad;
  r.wind_max_mps2 = 0.5;
  r.mocap_noise_max_m = 0.005;
  return r;
}

PerturbationRanges targetEnvelopeRanges() {
  PerturbationRanges r = safetyEnvelopeRanges();
  r.mocap_latency_max_s = 0.030;
  r.wind_max_mps2 = 0.3;
  return r;
}

bool withinRanges(const Perturbation& p, const PerturbationRanges& r) {
  const double tol = 1e-9;
  auto upTo = [&](double x, double max) { return x <= max + tol; };
  auto around = [&](double x, double centre, double error) {
    return std::fabs(x - centre) <= error + tol;
  };
  return upTo(p.mocap_latency_s, r.mocap_latency_max_s) &&
         p.mocap_rate_hz >= r.mocap_rate_min_hz - tol &&
         upTo(p.mocap_rate_hz, r.mocap_rate_max_hz) &&
         upTo(p.pose_dropout_fraction, r.pose_dropout_max) &&
         upTo(p.radio_latency_s, r.radio_latency_max_s) &&
         around(p.latency_config_error_s, 0.0, r.latency_config_error_max_s) &&
         around(p.mass_scale, 1.0, r.mass_error_max) &&
         around(p.thrust_scale, 1.0, r.thrust_error_max) &&
         upTo(std::max(p.motor_lag_scale, 1.0 / p.motor_lag_scale), r.motor_lag_scale_max) &&
         around(p.attitude_time_scale, 1.0, r.attitude_time_error_max) &&
         upTo(p.trim_rad.cwiseAbs().maxCoeff(), r.trim_max_rad) &&
         upTo(p.wind_mps2.norm(), r.wind_max_mps2) && upTo(p.mocap_noise_m, r.mocap_noise_max_m);
}

bool insideTargetEnvelope(const Perturbation& p) { return withinRanges(p, targetEnvelopeRanges()); }

Perturbation drawPerturbation(std::uint64_t seed, const PerturbationRanges& r) {
  std::mt19937_64 rng(seed);
  Perturbation p;
  // Fixed draw order; every draw is taken even where its range is empty.
  p.mocap_latency_s = uniform(&rng, 0.0, r.mocap_latency_max_s);
  const int period_min_ms = static_cast<int>(std::ceil(1000.0 / r.mocap_rate_max_hz - 1e-9));
  const int period_max_ms = static_cast<int>(std::floor(1000.0 / r.mocap_rate_min_hz + 1e-9));
  const int period_ms =
      period_min_ms +
      std::min(period_max_ms - period_min_ms,
               static_cast<int>(std::floor((period_max_ms - period_min_ms + 1) * uniform01(&rng))));
  p.mocap_rate_hz = 1000.0 / (kPhysicsStepMs * period_ms);
  p.pose_dropout_fraction = uniform(&rng, 0.0, r.pose_dropout_max);
  p.radio_latency_s = uniform(&rng, 0.0, r.radio_latency_max_s);
  p.latency_config_error_s =
      uniform(&rng, -r.latency_config_error_max_s, r.latency_config_error_max_s);
  p.mass_scale = 1.0 + uniform(&rng, -r.mass_error_max, r.mass_error_max);
  p.thrust_scale = 1.0 + uniform(&rng, -r.thrust_error_max, r.thrust_error_max);
  p.motor_lag_scale = std::pow(r.motor_lag_scale_max, uniform(&rng, -1.0, 1.0));
  p.attitude_time_scale =
      1.0 + uniform(&rng, -r.attitude_time_error_max, r.attitude_time_error_max);
  p.trim_rad.x() = uniform(&rng, -r.trim_max_rad, r.trim_max_rad);
  p.trim_rad.y() = uniform(&rng, -r.trim_max_rad, r.trim_max_rad);
  const double wind = uniform(&rng, 0.0, r.wind_max_mps2);
  const double direction = uniform(&rng, -kPi, kPi);
  p.wind_mps2 = wind * Eigen::Vector2d(std::cos(direction), std::sin(direction));
  p.mocap_noise_m = uniform(&rng, 0.0, r.mocap_noise_max_m);
  return p;
}

void applyPerturbation(const Perturbation& p, ClosedLoopConfig* config) {
  QuadrotorSimParams& sim = config->sim;
  sim.mocap_latency_s = p.mocap_latency_s;
  sim.mocap_rate_hz = p.mocap_rate_hz;
  sim.mocap_dropout_fraction = p.pose_dropout_fraction;
  sim.mocap_position_noise_std_m = p.mocap_noise_m;
  sim.mass_kg *= p.mass_scale;
  sim.thrust_map.c2_n_per_pwm2 *= p.thrust_scale;
  sim.thrust_map.c1_n_per_pwm *= p.thrust_scale;
  sim.thrust_map.c0_n *= p.thrust_scale;
  sim.motor_time_constant_s *= p.motor_lag_scale;
  sim.attitude_gains = scaleAttitudeResponse(sim.attitude_gains, p.attitude_time_scale);
  sim.thrust_axis_tilt_rad = p.trim_rad;
  const double wind_n = sim.mass_kg * p.wind_mps2.norm();
  sim.wind_enabled = wind_n > 0.0;
  sim.wind_mean_force_n = sim.mass_kg * Eigen::Vector3d(p.wind_mps2.x(), p.wind_mps2.y(), 0.0);
  sim.wind_gust_std_n = 0.25 * wind_n;
  sim.wind_correlation_time_s = 1.0;
  config->radio_latency_s = p.radio_latency_s;
  if (config->rectifier.barrier_model != BarrierModelKind::kPaperEcbf) {
    // The estimator predicts over the mocap latency, the braking model over the radio's.
    config->rectifier.braking.radio_latency_s = p.radio_latency_s;
    config->latency_compensation_s = std::max(0.0, p.mocap_latency_s + p.latency_config_error_s);
  } else {
    config->latency_compensation_s =
        std::max(0.0, p.mocap_latency_s + p.radio_latency_s + p.latency_config_error_s);
  }
}

}  // namespace cbf_teleop
