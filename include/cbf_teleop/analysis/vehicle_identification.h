// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "cbf_teleop/core/command.h"
#include "cbf_teleop/core/thrust_map.h"

namespace cbf_teleop {

/// A mocap pose at t_s [s] (the stamp the pose carries; world ENU, body FLU).
struct TimedPose {
  double t_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// A command sent at t_s [s] (cmd_vel as recorded), in the core's units.
struct TimedCommand {
  double t_s = 0.0;
  CrazyflieCommand command;
};

/// How identifyHover() and identifyAttitude() read a flight. Offline analysis, not flight code:
/// the defaults are the analysis choices, documented here.
struct IdentificationParams {
  ThrustMapParams thrust_map;       ///< Eq. (13) as configured (vehicle.thrust_map).
  double configured_mass_kg = 0.0;  ///< vehicle.mass_kg, > 0.
  /// A pose counts as hover when its speed is below this [m/s] and its tilt below
  /// hover_max_tilt_rad, with a flying thrust command (≥ kFirmwareThrustDeadbandPwm).
  double hover_max_speed_mps = 0.1;
  double hover_max_tilt_rad = 0.087;  ///< 5°.
  double hover_min_segment_s = 0.5;   ///< Shorter hover stretches are not used [s].
  double hover_min_total_s = 2.0;     ///< Less hover in total: no estimate [s].
  double velocity_window_s = 0.1;     ///< Central-difference window of the velocity [s].
  /// The attitude fit searches τ in [0.005, this] s.
  double max_time_constant_s = 1.0;
  /// Less standard deviation of the commanded roll and pitch than this [rad]: no estimate.
  double min_attitude_excitation_rad = 0.017;  ///< 1°.

  /// Every violated rule, as "key: rule" (empty when valid).
  std::vector<std::string> validate() const;
};

/// The effective mass behind eq. (13): on hover stretches the vertical dynamics
///   m·v̇_z = F(PWM)·cos(tilt) − m·g,   F = eq. (13) × num_rotors of the configured map,
/// integrated over each stretch k of length T_k, give m = Σ_k ∫F·cos(tilt)dt / Σ_k (g·T_k +
/// Δv_z,k). A battery that sags, prop guards or markers change it; the vertical barriers depend on
/// F/m, so either the mass or a scale on eq. (13) (thrust_scale = m_configured / m) fixes them.
struct HoverFit {
  bool ok = false;
  std::string message;  ///< Why not ok, or a summary.
  int segments = 0;
  double duration_s = 0.0;    ///< Total hover used [s].
  double mean_pwm = 0.0;      ///< Mean thrust command over it [PWM].
  double mass_kg = 0.0;       ///< Effective mass [kg].
  double thrust_scale = 0.0;  ///< configured_mass_kg / mass_kg: multiply c2, c1, c0 by it.
};

/// The onboard attitude loop as a first-order lag of the commanded roll φ and pitch θ,
///   τ·ẋ = u + b − x   (x the measured angle of eq. (1), u the command, b a constant offset),
/// fitted by least squares on both axes over every flying stretch (thrust command ≥ the
/// firmware's dead band), simulated from the measured angle at the start of each stretch with
/// the command held between its stamps. b is the angle the vehicle holds at zero command: a
/// mocap rigid body or a frame that is not level. Pose stamps taken at arrival add the mocap
/// latency to τ (shift them with the latency first).
struct AttitudeFit {
  bool ok = false;
  std::string message;
  double time_constant_s = 0.0;   ///< τ [s].
  double rms_error_rad = 0.0;     ///< Residual of the fit [rad].
  double roll_offset_rad = 0.0;   ///< b for roll [rad].
  double pitch_offset_rad = 0.0;  ///< b for pitch [rad].
  double duration_s = 0.0;        ///< Flying time used [s].
};

/// Hover fit of a flight: poses and commands each sorted by time. Precondition: params valid.
HoverFit identifyHover(const std::vector<TimedPose>& poses,
                       const std::vector<TimedCommand>& commands,
                       const IdentificationParams& params);

/// Attitude fit of a flight: poses and commands each sorted by time. Precondition: params valid.
AttitudeFit identifyAttitude(const std::vector<TimedPose>& poses,
                             const std::vector<TimedCommand>& commands,
                             const IdentificationParams& params);

}  // namespace cbf_teleop
