// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <string>
#include <vector>

#include "cbf_teleop/analysis/training_round.h"
#include "cbf_teleop/training/rumble_cue.h"
#include "cbf_teleop/training/training_log.h"
#include "cbf_teleop/training/training_recorder.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"

namespace cbf_teleop {
namespace wrapper {

/// Pilot training: the training log, how rounds are scored and the haptic cue
/// (config/training.yaml; rectifier.launch sets pilot_name, database, vehicle_name and rumble
/// from its arguments):
///
/// ```yaml
/// training:
///   database: ""                  # the lab's training log (SQLite file); "" = no log
///   pilot_name: unknown           # who flies (launch: pilot_name:=)
///   vehicle_name: crazyflie       # which vehicle; unique in a lab (one round at a time each)
///   # override_threshold_mps2:    # optional: a step counts as overridden above this ‖û − u‖,
///                                 # (0, 10]; by default kOverrideThreshold_mps2, the threshold
///                                 # the flight analysis counts overrides at
///   airborne_above_arming_m: 0.05 # airborne: this far above the arming height, (0, 1]
///   entry_margin_m: 0.05          # closest approach counted once this far inside, (0, 0.5]
///   checkpoint_period_s: 1.0      # a running round is written this often, [0.1, 60]
///   rumble:                       # the haptic cue (joy's set_feedback, joystick_node)
///     enabled: false
///     full_scale_mps2: 4.0        # ‖û − u‖ of full rumble, (override threshold, 20]
///     max_rate_hz: 10.0           # feedback messages per second at most, (0, 50]
///     min_change: 0.05            # smallest change worth a message, [0, 0.5]
///     refresh_s: 0.5              # a rumble is sent again this often while it lasts, (0, 5]
/// ```
/// The whole block is optional (bags recorded before it, configurations without training): no
/// log and no rumble then. When it is there every key is required.
struct TrainingConfig {
  bool log_enabled = false;  ///< `database` is not empty.
  training::LogOptions log;  ///< Path from `database`; the rest as LogOptions' defaults.
  std::string pilot_name = "unknown";
  std::string vehicle_name;
  RoundParams round;
  double checkpoint_period_s = 1.0;
  training::RumbleParams rumble;  ///< Off unless the block says enabled: true.
};

/// Reads `training` (a child of `top`) if it is there, with every error as "training.key: rule".
TrainingConfig readTrainingConfig(YamlReader& top);

/// A digest of the parameter tree `yaml_text` (what a node publishes on ~config) without its
/// `training` block: equal for equal configurations whoever flies them and in whatever order the
/// keys were written (maps are compared sorted). 16 hex digits (64-bit FNV-1a), "" for text that
/// is not YAML.
std::string configDigest(const std::string& yaml_text);

/// The SessionInfo of a training log for a node flying `barriers` (the rectifier's, derived
/// speed limits included) with `training` and the parameter tree `config_yaml`.
training::SessionInfo trainingSession(const TrainingConfig& training, const std::string& scenario,
                                      const std::vector<NamedBarrier>& barriers,
                                      const std::string& config_yaml, const std::string& source);

}  // namespace wrapper
}  // namespace cbf_teleop
