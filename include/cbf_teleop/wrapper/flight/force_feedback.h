// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <linux/input.h>
#include <sensor_msgs/JoyFeedbackArray.h>

#include <string>

// Gamepad rumble through Linux force feedback (FF_RUMBLE on the pad's /dev/input/event*
// device), for joystick_node's `joy/set_feedback`, read as the `joy` driver reads it.

namespace cbf_teleop {
namespace wrapper {

/// The two rumble motors' levels, each in [0, 1].
struct RumbleLevels {
  double strong = 0.0;  ///< The heavy, low-frequency motor (joy: feedback id 0).
  double weak = 0.0;    ///< The light one (joy: any other id).
  bool zero() const { return strong == 0.0 && weak == 0.0; }
  bool operator==(const RumbleLevels& o) const { return strong == o.strong && weak == o.weak; }
};

/// The rumble a feedback message asks for, as joy applies it: each TYPE_RUMBLE entry sets the
/// strong motor (id 0) or the weak one (any other id) from `previous`, its intensity clamped to
/// [0, 1] (NaN: 0); other types are ignored. False when the message has no rumble entry.
bool rumbleFromFeedback(const sensor_msgs::JoyFeedbackArray& msg, const RumbleLevels& previous,
                        RumbleLevels* levels);

/// The FF_RUMBLE effect with `levels` (magnitudes 0..0xFFFF), playing length_ms once, under
/// effect `id` (−1: a new one).
ff_effect rumbleEffect(const RumbleLevels& levels, int id, int length_ms);

/// The event device of the joystick device `js_path` (/dev/input/js0, or a link to it): the
/// `eventN` beside `jsN` under <sysfs_input>/jsN/device/, as /dev/input/eventN; "" if none.
std::string eventDeviceOf(const std::string& js_path,
                          const std::string& sysfs_input = "/sys/class/input");

/// Applies rumble at most max_rate_hz (each is an ioctl on the pad), the latest level winning; a
/// stop is applied at once. Pure: time is an argument.
class RumbleThrottle {
 public:
  /// Precondition: max_rate_hz > 0.
  explicit RumbleThrottle(double max_rate_hz) : period_s_(1.0 / max_rate_hz) {}

  /// A request (each one renews the effect's playback, a repeated level too).
  void request(const RumbleLevels& levels) {
    wanted_ = levels;
    pending_ = true;
  }
  /// True (with the levels in *out) when a request should be applied now.
  bool due(double t_s, RumbleLevels* out);

 private:
  double period_s_;
  RumbleLevels wanted_;
  bool applied_once_ = false;
  bool pending_ = false;
  double last_s_ = 0.0;
};

/// A pad's force feedback: one FF_RUMBLE effect, uploaded again for every new level and played
/// for length_ms, so that it stops by itself when nothing renews it.
class ForceFeedback {
 public:
  ForceFeedback() = default;
  ~ForceFeedback() { close(); }
  ForceFeedback(const ForceFeedback&) = delete;
  ForceFeedback& operator=(const ForceFeedback&) = delete;

  /// Opens `event_path` read-write and checks that it can rumble. False with *error otherwise.
  bool open(const std::string& event_path, std::string* error);
  /// Plays `levels` for length_ms (zero levels stop it). False with *error on a failed call.
  bool play(const RumbleLevels& levels, int length_ms, std::string* error);
  void close();
  bool isOpen() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
  int effect_id_ = -1;
};

}  // namespace wrapper
}  // namespace cbf_teleop
