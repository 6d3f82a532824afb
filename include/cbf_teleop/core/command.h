// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cmath>

namespace cbf_teleop {

/// A command as the Crazyflie's onboard attitude controller receives it (crazyflie_ros cmd_vel),
/// in SI units and REP-103 signs. The wrapper converts to and from geometry_msgs/Twist:
/// linear.x = pitch [deg], linear.y = roll [deg], angular.z = −yaw rate [deg/s] (crazyflie_ros
/// counts clockwise positive), linear.z = thrust [PWM].
struct CrazyflieCommand {
  double roll_rad = 0.0;        ///< φ, Z-X-Y Euler angle of eq. (1); > 0 accelerates along −y'.
  double pitch_rad = 0.0;       ///< θ; > 0 accelerates along +x' (x' = yaw-aligned forward).
  double yaw_rate_radps = 0.0;  ///< ψ̇, counter-clockwise seen from above is positive.
  double thrust_pwm = 0.0;      ///< The same PWM for every motor, 0..65535 (firmware: < 1000 is 0).
};

/// Every field of `c` is finite.
inline bool finite(const CrazyflieCommand& c) {
  return std::isfinite(c.roll_rad) && std::isfinite(c.pitch_rad) &&
         std::isfinite(c.yaw_rate_radps) && std::isfinite(c.thrust_pwm);
}

}  // namespace cbf_teleop
