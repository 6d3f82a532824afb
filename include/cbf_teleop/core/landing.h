// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include "cbf_teleop/core/command.h"
#include "cbf_teleop/core/learned_vehicle.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/core/thrust_map.h"

namespace cbf_teleop {

/// How a failsafe lands on the state estimate, measured or coasting (FlightSupervisor's
/// pose-lost and rectifier-failed failsafes). Validated as part of SupervisorParams.
struct LandingParams {
  /// The descent speed starts at this [m/s] and grows by speed_ramp_mps2 per second up to
  /// max_speed_mps. The ramp is what brings down a vehicle the model believes faster than it is
  /// (a learned hover thrust a little high): its speed error grows with time, and the ramp
  /// outgrows it.
  double start_speed_mps = 0.0;
  double speed_ramp_mps2 = 0.0;          ///< [m/s²], ≥ 0.
  double max_speed_mps = 0.0;            ///< [m/s], ≥ start_speed_mps.
  double velocity_gain_per_s = 0.0;      ///< k of a = k·(v_ref − v) [1/s].
  double max_tilt_rad = 0.0;             ///< Largest roll and pitch it commands [rad].
  double max_vertical_accel_mps2 = 0.0;  ///< |a_z| of the law is clamped to this [m/s²], < g.

  /// The descent speed [m/s] after landing_s [s] of landing.
  double descentSpeedMps(double landing_s) const;
};

/// The command that brings a vehicle at `state`, landing_s [s] into the landing, to rest
/// horizontally and down at the descent speed: the velocity law a = k·(v_ref − v),
/// v_ref = (0, 0, −descentSpeedMps(landing_s)), its vertical part clamped to
/// ±max_vertical_accel_mps2, flown as `vehicle` learned it (LearnedVehicle::command(): at rest
/// that is the hover thrust the observer learned and the tilt that cancels the trim it learned).
/// The thrust tilts at most max_tilt_rad: the horizontal part of the specific thrust is
/// shortened in its own direction, so a fast vehicle brakes at the largest deceleration the tilt
/// gives and then proportionally. The yaw rate is zero and the thrust is thrustToPwm() of the
/// command's; the result is always finite with |φ|, |θ| ≤ max_tilt_rad. Preconditions: params
/// and thrust_map validate, vehicle.mass_kg > 0 and thrust_scale > 0, state finite.
CrazyflieCommand landingCommand(const LandingParams& params, const LearnedVehicle& vehicle,
                                const ThrustMapParams& thrust_map, const VehicleState& state,
                                double landing_s);

}  // namespace cbf_teleop
