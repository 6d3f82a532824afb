// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "cbf_teleop/sim/closed_loop.h"

namespace cbf_teleop {

/// How one flight's vehicle, mocap and radio differ from what the rectifier is configured for
/// (a point of the safety envelope). The rectifier is told none of it except the latencies,
/// configured latency_config_error_s off the truth (see applyPerturbation()). The defaults are the
/// nominal flight of crazyflie2SimParams(): 100 Hz mocap, 10 ms, 1 mm noise, everything else exact.
struct Perturbation {
  double mocap_latency_s = 0.010;  ///< Capture → delivery [s], in [0, 0.1].
  /// Mocap rate [Hz], in [20, 1000]; its period must be a whole number of the simulator's
  /// 1 ms physics steps (e.g. 50, 100, 125, 200, 250, 333.3…).
  double mocap_rate_hz = 100.0;
  double pose_dropout_fraction = 0.0;  ///< Share of poses lost, in [0, 0.5].
  double radio_latency_s = 0.0;        ///< Command → firmware [s], in [0, 0.1].
  /// Configured latency minus the true mocap + radio latency [s], in [−0.05, 0.05] (the target
  /// allows ±10 ms); the configured value is clamped at 0.
  double latency_config_error_s = 0.0;
  double mass_scale = 1.0;           ///< True mass / configured mass, in [0.5, 1.5].
  double thrust_scale = 1.0;         ///< True eq. (13) thrust / configured, in [0.5, 1.5].
  double motor_lag_scale = 1.0;      ///< Motor time constant × this, in [0.25, 4].
  double attitude_time_scale = 1.0;  ///< Attitude-loop response time × this, in [0.5, 2].
  /// Thrust-axis tilt in the body frame mocap sees (roll, pitch) [rad], each in [−5°, 5°].
  Eigen::Vector2d trim_rad = Eigen::Vector2d::Zero();
  /// Mean horizontal wind as an acceleration (world x, y) [m/s²], norm ≤ 2; gusts of a quarter
  /// of its norm (std per axis, 1 s correlation) ride on it.
  Eigen::Vector2d wind_mps2 = Eigen::Vector2d::Zero();
  double mocap_noise_m = 0.001;  ///< Position noise std per axis [m], in [0, 0.02].

  /// Every violated rule as "key: rule" (empty when valid).
  std::vector<std::string> validate() const;
  /// One line, every field with its unit, for logs and replay files.
  std::string format() const;
};

/// The ranges flights are drawn from: each field is uniform between its bounds, independently
/// (motor lag log-uniform; the wind's direction uniform and its norm uniform in [0, max]; the
/// mocap period a whole number of ms uniform between the rates' periods).
struct PerturbationRanges {
  double mocap_latency_max_s = 0.0;
  double mocap_rate_min_hz = 100.0, mocap_rate_max_hz = 100.0;
  double pose_dropout_max = 0.0;
  double radio_latency_max_s = 0.0;
  double latency_config_error_max_s = 0.0;  ///< ± this.
  double mass_error_max = 0.0;              ///< mass_scale in 1 ± this.
  double thrust_error_max = 0.0;            ///< thrust_scale in 1 ± this.
  double motor_lag_scale_max = 1.0;         ///< motor_lag_scale in [1/this, this].
  double attitude_time_error_max = 0.0;     ///< attitude_time_scale in 1 ± this.
  double trim_max_rad = 0.0;                ///< Each trim component in ± this.
  double wind_max_mps2 = 0.0;
  double mocap_noise_max_m = 0.0;  ///< Noise in [0, this].
};

/// The safety envelope, the vehicles and labs the rectifier must serve: mocap latency 0–60 ms, rate
/// 50–333 Hz (360 Hz has no whole-ms period; 333 Hz is the fastest with one), dropouts to 20 %,
/// radio latency 0–20 ms, configured latency ±10 ms off, mass and thrust ±15 %, motor lag ×0.5–2,
/// attitude time constant ±30 %, trim ±2°, wind to 0.5 m/s², mocap noise to 5 mm: the target
/// envelope and beyond it in latency and wind, to find where the envelope ends.
PerturbationRanges safetyEnvelopeRanges();

/// The target envelope, exactly: inside it the deepest exit must be ≤ 2 cm and nothing may crash.
/// Mocap latency ≤ 30 ms with the configured latency within ±10 ms of the truth, mass and thrust
/// map ±15 %, motor lag ×0.5–2, attitude time constant ±30 %, trim ±2° per axis, wind ≤ 0.3
/// m/s², 50–333 Hz mocap with up to 20 % of the poses dropped, radio latency ≤ 20 ms, mocap
/// noise ≤ 5 mm. Every draw from it is insideTargetEnvelope().
PerturbationRanges targetEnvelopeRanges();

/// True when every field of `p` lies within `ranges` (the latency error and trim components
/// within ±, mass and thrust within 1 ± their error, motor lag within [1/max, max], wind norm and
/// the rest up to their maximum, the rate between its bounds), to within 1e-9.
bool withinRanges(const Perturbation& p, const PerturbationRanges& ranges);

/// withinRanges(p, targetEnvelopeRanges()).
bool insideTargetEnvelope(const Perturbation& p);

/// One perturbation drawn from `ranges` with `seed` (std::mt19937_64, a fixed draw order): the
/// same seed, the same perturbation on every platform.
Perturbation drawPerturbation(std::uint64_t seed, const PerturbationRanges& ranges);

/// Applies `p` to a nominal flight: the simulator's mocap latency, rate, noise and dropouts, its
/// mass, eq. (13) coefficients (× thrust_scale), motor time constant, attitude gains
/// (scaleAttitudeResponse()), thrust-axis tilt and wind; the closed loop's radio latency; and
/// the rectifier's configured latencies: with the braking models the estimator's
/// latency_compensation_s = true mocap latency + error and braking.radio_latency_s = the true
/// radio latency; with the paper's ECBF (no radio term) latency_compensation_s = mocap + radio +
/// error; clamped at 0. Everything else — the rectifier's mass, thrust map, time constants and
/// model, the pilot's beliefs — stays as configured.
/// Precondition: p.validate() is empty.
void applyPerturbation(const Perturbation& p, ClosedLoopConfig* config);

}  // namespace cbf_teleop
