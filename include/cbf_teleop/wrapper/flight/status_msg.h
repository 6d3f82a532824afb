// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cbf_teleop/RectifierStatus.h>
#include <ros/time.h>

#include <cstdint>
#include <string>
#include <vector>

#include "cbf_teleop/core/expertise.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/core/supervised_rectifier.h"
#include "cbf_teleop/training/training_log.h"
#include "cbf_teleop/wrapper/flight/config/node_config.h"

namespace cbf_teleop {
namespace wrapper {

/// Pilot training as the node last observed it: the training log and the round being recorded
/// (log_state kOff without a log; the round and the counters are then not reported), and the
/// haptic cue.
struct TrainingStatus {
  training::LogState log_state = training::LogState::kOff;
  std::uint32_t round = 0;  ///< Rounds begun since the node started.
  bool round_running = false;
  long log_dropped = 0;           ///< Round updates dropped because the writer fell behind.
  long log_write_errors = 0;      ///< Failed opens and writes of the database.
  double rumble_intensity = 0.0;  ///< The rumble last sent to the gamepad, [0, 1].
};

/// What rectifier_node's ~status reports besides the step itself: its stamps and counters (for
/// the replay, see RectifierStatus.msg), the step's wall time, the expertise so far, the link and
/// the emergency call and pilot training as the node last observed them.
struct StatusContext {
  ros::Time stamp;              ///< The step's time as a message stamp (header.stamp).
  ros::Time joy_stamp;          ///< header.stamp of the latest joystick message.
  ros::Time joy_receive_stamp;  ///< When the node received it.
  ros::Time pose_stamp;         ///< header.stamp of the newest pose.
  std::uint32_t tick = 0;       ///< The node's step counter.
  std::uint32_t poses_fused = 0;
  std::uint32_t pose_seq = 0;  ///< header.seq of the newest fused pose.
  std::uint32_t joy_received = 0;
  std::uint32_t joy_received_this_tick = 0;
  std::uint32_t joy_seq = 0;  ///< header.seq of the latest joystick message.
  double step_time_s = 0.0;   ///< Wall time the step took [s].
  /// An arm refusal the reason still names after its tick (the node holds one for a while while
  /// DISARMED, so nobody has to catch the one tick it happened); kNone for none.
  ArmRefusal shown_refusal = ArmRefusal::kNone;
  Expertise expertise;  ///< Eq. (21) over the ARMED steps so far.
  LinkObservation link;
  std::string emergency_call;  ///< The emergency service call's state; empty without one.
  TrainingStatus training;
};

/// The ~status message of one step: mode and reason (with a refusal or what is not ready), the
/// inputs' stamps and ages, the estimate the step used, the final and the pilot's commands, the
/// barrier model and latencies, u and û, every constraint (named after `barriers`, the
/// rectifier's) with h, ḣ and whether it is active, the QP ("not run" when the rectifier did not
/// run), the expertise, the link, the emergency call and pilot training (the pilot's name from
/// config.training, with a training log only). Pure: no ROS master needed.
cbf_teleop::RectifierStatus toStatusMsg(const NodeConfig& config, const SupervisedStep& step,
                                        const std::vector<NamedBarrier>& barriers,
                                        const StatusContext& context);

}  // namespace wrapper
}  // namespace cbf_teleop
