// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <ros/time.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/replay/message_definition.h"
#include "cbf_teleop/wrapper/replay/replay_bag.h"

// Reading a recorded cbf_teleop/RectifierStatus by field name, with the definition its bag
// connection carries: a bag recorded by an earlier (or later) version of this package, whose
// status has other fields or the same fields in another order, replays like one of this version.

namespace cbf_teleop {
namespace wrapper {

/// Decodes recorded statuses of one definition into StatusSample.
///  * Needed (without any of them the status cannot be tied to the inputs or compared, and
///    prepare() fails): header.stamp, tick, poses_fused, pose_seq, joy_received,
///    joy_received_this_tick, joy_seq, joy_receive_stamp, mode, estimator_initialized,
///    position, velocity, yaw_rad, tilt_rad, pose_age_s, roll_rad, pitch_rad, yaw_rate_radps,
///    thrust_pwm.
///  * Optional: expertise_* (then not reported), link_* (then the link counts as not
///    checked, as it did for nodes before the link check) and measured_roll_rad,
///    measured_pitch_rad, attitude_age_s (then level and fresh, as nodes before them had it).
/// Every other field, whatever its type, is skipped.
class RecordedStatusReader {
 public:
  /// Parses `definition` (a connection's message_definition) of type cbf_teleop/RectifierStatus.
  /// False, with why, when it does not parse or lacks a needed field.
  bool prepare(const std::string& definition, std::string* why);

  /// After prepare(): the optional fields the definition lacks, with what the replay assumes
  /// instead, one line each (empty when it has them all).
  std::vector<std::string> missingOptional() const;

  /// Decodes one serialised status received at bag_time. False, with why, when its bytes do
  /// not fit the definition or a needed field's value does not convert (a tick of 2.5).
  bool decode(const std::uint8_t* data, std::size_t size, const ros::Time& bag_time,
              StatusSample* out, std::string* why);

 private:
  std::unique_ptr<FieldReader> reader_;
};

}  // namespace wrapper
}  // namespace cbf_teleop
