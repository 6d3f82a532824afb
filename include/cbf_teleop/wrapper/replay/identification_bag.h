// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <string>
#include <vector>

#include "cbf_teleop/analysis/vehicle_identification.h"

namespace cbf_teleop {
namespace wrapper {

/// What identify_vehicle reads from a bag.
struct IdentificationBagOptions {
  std::string pose_topic = "/pose";    ///< geometry_msgs/PoseStamped (mocap).
  std::string cmd_topic = "/cmd_vel";  ///< geometry_msgs/Twist (crazyflie_ros convention).
  /// Subtracted from every pose stamp [s]: a mocap client that stamps at arrival (vrpn_client_ros)
  /// adds its latency to the attitude lag otherwise.
  double pose_latency_s = 0.0;
};

/// Reads the poses (by header stamp, minus the latency) and the commands (by bag time: a Twist
/// has no stamp; fromTwist()) of `bag_path`, each sorted by time. False with *error set when the
/// bag cannot be read, a topic is missing or has another type.
bool readIdentificationBag(const std::string& bag_path, const IdentificationBagOptions& options,
                           std::vector<TimedPose>* poses, std::vector<TimedCommand>* commands,
                           std::string* error);

/// The lines to put in the vehicle file (config/crazyflie2.yaml) for the fits, as YAML with
/// comments: vehicle.mass_kg from the hover fit (or, commented out, the equivalent scale of
/// eq. (13)), vehicle.attitude_time_constant_s from the attitude fit, and the roll/pitch
/// offsets as a comment. A fit that failed is a comment saying why.
std::string vehicleFileLines(const HoverFit& hover, const AttitudeFit& attitude,
                             const IdentificationParams& params);

}  // namespace wrapper
}  // namespace cbf_teleop
