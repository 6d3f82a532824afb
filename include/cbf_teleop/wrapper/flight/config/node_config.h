// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/joystick_map.h"
#include "cbf_teleop/wrapper/flight/config/rectifier_config.h"
#include "cbf_teleop/wrapper/flight/config/training_config.h"
#include "cbf_teleop/wrapper/flight/conversions.h"

namespace cbf_teleop {
namespace wrapper {

/// Everything rectifier_node needs: the rectifier configuration plus the supervisor
/// (`supervisor:` of config/rectifier.yaml: timeouts, failsafes, yaw hold), the joystick mapping
/// (`joystick:`, config/joystick/*.yaml) and the node's own settings (`node:`); the keys are in
/// doc/parameters.md.
struct NodeConfig {
  RectifierConfig rectifier;
  SupervisorParams supervisor;
  JoystickMapping joystick;
  double rate_hz = 0.0;  ///< [10, 1000]: the firmware levels out after 0.5 s without commands.
  bool trigger_on_pose = false;
  bool pose_from_tf = false;
  std::string world_frame;      ///< Not empty.
  std::string vehicle_frame;    ///< Not empty with pose_from_tf.
  double marker_rate_hz = 0.0;  ///< [1, 60].
  /// A valid ROS name or empty (none): checked at start-up, since resolving a bad one when B is
  /// pressed would throw in the loop.
  std::string emergency_service;
  double emergency_timeout_s = 0.0;  ///< (0, 5]
  bool link_check = true;            ///< Judge the link (FlightSupervisor policy (e)).
  std::string link_topic;            ///< Driver topic that must be fresh ("" = subscriber only).
  /// The driver's readiness probe ("" = none): called with an empty list once per link
  /// session; the link counts only once it answered (LinkObservation::ready).
  std::string link_ready_service;
  double shutdown_zero_s = 0.0;  ///< Zero thrust published on the way out [s], [0.1, 5].
  CmdVelTrim trim;               ///< node.roll_trim_deg, node.pitch_trim_deg, each in [-10, 10].
  TrainingConfig training;       ///< The training log and the haptic cue (training.*).

  /// Every rule the configuration breaks, as "key: rule" with the key's dotted path: the
  /// rectifier's (RectifierConfig::validate()), the supervisor's and the joystick mapping's
  /// own, the node's settings above, and the rules across files, once the rectifier's part
  /// holds: the joystick-lost landing disarms below the scenario's lowest floor, the pose
  /// timeout is within the estimator's max_gap_s, and the poles are slow enough for rate_hz.
  std::vector<std::string> validate() const;
};

/// Reads a NodeConfig from the merged parameter files and validates it: every error, of reading
/// (missing, mistyped and unknown keys) and of validate(), as "key: rule". `out` is set only when
/// the list is empty. With `log`, every key read is appended to it.
std::vector<std::string> loadNodeConfig(const YAML::Node& root, NodeConfig* out,
                                        KeyLog* log = nullptr);

}  // namespace wrapper
}  // namespace cbf_teleop
