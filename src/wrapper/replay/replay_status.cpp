// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/replay_status.h"

#include <string>
#include <utility>

namespace cbf_teleop {
namespace wrapper {
namespace {

/// The status fields the replay reads, by path; needed ones first.
enum StatusField : std::size_t {
  kStamp,
  kTick,
  kPosesFused,
  kPoseSeq,
  kJoyReceived,
  kJoyReceivedThisTick,
  kJoySeq,
  kJoyReceiveStamp,
  kMode,
  kEstimatorInitialized,
  kPositionX,
  kPositionY,
  kPositionZ,
  kVelocityX,
  kVelocityY,
  kVelocityZ,
  kYaw,
  kTilt,
  kPoseAge,
  kRoll,
  kPitch,
  kYawRate,
  kThrust,
  // Optional from here.
  kExpertiseRoll,
  kExpertisePitch,
  kExpertiseThrust,
  kExpertiseAcceleration,
  kExpertiseDuration,
  kLinkChecked,
  kLinkCmdSubscribers,
  kLinkMessageRequired,
  kLinkMessageAge,
  kLinkReadyRequired,
  kLinkReady,
  kJoyPublishersConnected,
  kPosePublishersConnected,
  kClockStalled,
  kMeasuredRoll,
  kMeasuredPitch,
  kAttitudeAge,
  kCoasting,
  kBarrierMargin,
  kNumStatusFields,
};
constexpr std::size_t kFirstOptional = kExpertiseRoll;

const char* const kPaths[kNumStatusFields] = {
    "header.stamp",
    "tick",
    "poses_fused",
    "pose_seq",
    "joy_received",
    "joy_received_this_tick",
    "joy_seq",
    "joy_receive_stamp",
    "mode",
    "estimator_initialized",
    "position.x",
    "position.y",
    "position.z",
    "velocity.x",
    "velocity.y",
    "velocity.z",
    "yaw_rad",
    "tilt_rad",
    "pose_age_s",
    "roll_rad",
    "pitch_rad",
    "yaw_rate_radps",
    "thrust_pwm",
    "expertise_roll_rad2",
    "expertise_pitch_rad2",
    "expertise_thrust_n2",
    "expertise_acceleration_m2ps4",
    "expertise_duration_s",
    "link_checked",
    "link_cmd_subscribers",
    "link_message_required",
    "link_message_age_s",
    "link_ready_required",
    "link_ready",
    "joy_publishers_connected",
    "pose_publishers_connected",
    "clock_stalled",
    "measured_roll_rad",
    "measured_pitch_rad",
    "attitude_age_s",
    "coasting",
    "barrier_margin_m",
};

}  // namespace

bool RecordedStatusReader::prepare(const std::string& definition, std::string* why) {
  reader_.reset();
  MessageDefinition parsed;
  std::string problem;
  if (!parsed.parse("cbf_teleop/RectifierStatus", definition, &problem)) {
    *why = "its message definition does not parse (" + problem + ")";
    return false;
  }
  auto reader = std::make_unique<FieldReader>(
      std::move(parsed), std::vector<std::string>(std::begin(kPaths), std::end(kPaths)));
  std::string missing;
  for (std::size_t i = 0; i < kFirstOptional; ++i) {
    if (!reader->found(i)) missing += (missing.empty() ? "" : ", ") + std::string(kPaths[i]);
  }
  if (!missing.empty()) {
    *why = "it has no " + missing + " (what ties a status to the inputs it used)";
    return false;
  }
  reader_ = std::move(reader);
  return true;
}

std::vector<std::string> RecordedStatusReader::missingOptional() const {
  std::vector<std::string> lines;
  if (!reader_) return lines;
  bool expertise = true, link = true;
  for (std::size_t i = kExpertiseRoll; i <= kExpertiseDuration; ++i) expertise &= reader_->found(i);
  for (std::size_t i = kLinkChecked; i <= kLinkMessageAge; ++i) link &= reader_->found(i);
  if (!expertise) lines.push_back("no expertise_* fields: the recorded expertise is not reported");
  if (!link) {
    lines.push_back(
        "no link_* fields: the link is taken as not checked, as nodes before the link check "
        "did");
  }
  return lines;
}

bool RecordedStatusReader::decode(const std::uint8_t* data, std::size_t size,
                                  const ros::Time& bag_time, StatusSample* out, std::string* why) {
  if (!reader_) {
    *why = "no definition prepared";
    return false;
  }
  FieldReader& r = *reader_;
  if (!r.read(data, size, why)) return false;
  std::size_t bad = kNumStatusFields;
  auto need = [&bad](bool ok, std::size_t i) {
    if (!ok && bad == kNumStatusFields) bad = i;
  };
  StatusSample s;
  s.bag_time = bag_time;
  std::uint32_t sec = 0, nsec = 0;
  need(r.time(kStamp, &sec, &nsec) && nsec < 1000000000u, kStamp);
  s.stamp = ros::Time(sec, nsec < 1000000000u ? nsec : 0);
  need(r.unsignedInteger(kTick, &s.tick), kTick);
  need(r.unsignedInteger(kPosesFused, &s.poses_fused), kPosesFused);
  need(r.unsignedInteger(kPoseSeq, &s.pose_seq), kPoseSeq);
  need(r.unsignedInteger(kJoyReceived, &s.joy_received), kJoyReceived);
  need(r.unsignedInteger(kJoyReceivedThisTick, &s.joy_received_this_tick), kJoyReceivedThisTick);
  need(r.unsignedInteger(kJoySeq, &s.joy_seq), kJoySeq);
  need(r.time(kJoyReceiveStamp, &sec, &nsec) && nsec < 1000000000u, kJoyReceiveStamp);
  s.joy_receive_stamp = ros::Time(sec, nsec < 1000000000u ? nsec : 0);
  std::uint32_t mode = 0;
  need(r.unsignedInteger(kMode, &mode) && mode <= 255u, kMode);
  s.mode = static_cast<std::uint8_t>(mode);
  need(r.boolean(kEstimatorInitialized, &s.estimator_initialized), kEstimatorInitialized);
  for (int axis = 0; axis < 3; ++axis) {
    need(r.number(kPositionX + axis, &s.state.position_m[axis]), kPositionX + axis);
    need(r.number(kVelocityX + axis, &s.state.velocity_mps[axis]), kVelocityX + axis);
  }
  need(r.number(kYaw, &s.state.yaw_rad), kYaw);
  need(r.number(kTilt, &s.state.tilt_rad), kTilt);
  need(r.number(kPoseAge, &s.pose_age_s), kPoseAge);
  need(r.number(kRoll, &s.command.roll_rad), kRoll);
  need(r.number(kPitch, &s.command.pitch_rad), kPitch);
  need(r.number(kYawRate, &s.command.yaw_rate_radps), kYawRate);
  need(r.number(kThrust, &s.command.thrust_pwm), kThrust);
  if (bad != kNumStatusFields) {
    *why = std::string("field ") + kPaths[bad] + " (" + toString(r.type(bad)) +
           ") has a value the replay cannot use";
    return false;
  }
  // Optional fields keep the defaults when absent or unconvertible.
  r.number(kExpertiseRoll, &s.expertise.roll_rad2);
  r.number(kExpertisePitch, &s.expertise.pitch_rad2);
  r.number(kExpertiseThrust, &s.expertise.thrust_n2);
  r.number(kExpertiseAcceleration, &s.expertise.acceleration_m2ps4);
  r.number(kExpertiseDuration, &s.expertise.duration_s);
  r.boolean(kLinkChecked, &s.link.checked);
  std::int32_t subscribers = 0;
  if (r.signedInteger(kLinkCmdSubscribers, &subscribers)) s.link.cmd_subscribers = subscribers;
  r.boolean(kLinkMessageRequired, &s.link.message_required);
  r.number(kLinkMessageAge, &s.link.message_age_s);
  r.boolean(kLinkReadyRequired, &s.link.ready_required);
  r.boolean(kLinkReady, &s.link.ready);
  // The sources as the supervisor saw them, where the status has them (the publishers connected;
  // the names heard and the changed parameters are arrays, which the replay does not read).
  std::int32_t publishers = 0;
  if (r.signedInteger(kJoyPublishersConnected, &publishers)) s.sources.joy_publishers = publishers;
  if (r.signedInteger(kPosePublishersConnected, &publishers)) {
    s.sources.pose_publishers = publishers;
  }
  r.boolean(kClockStalled, &s.sources.clock_stalled);
  // The measured attitude the estimate carried (zero, level and fresh, before the status had it).
  s.attitude_recorded = r.number(kMeasuredRoll, &s.state.roll_rad) &&
                        r.number(kMeasuredPitch, &s.state.pitch_rad) &&
                        r.number(kAttitudeAge, &s.state.attitude_age_s);
  // Whether the estimate was coasting through a mocap gap, and the margin every position barrier
  // was judged with then (worked out from the pose age before the status had them).
  s.coast_recorded = r.boolean(kCoasting, &s.state.coasting) &&
                     r.number(kBarrierMargin, &s.state.barrier_margin_m);
  *out = s;
  return true;
}

}  // namespace wrapper
}  // namespace cbf_teleop
