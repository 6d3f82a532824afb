// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <string>
#include <vector>

namespace cbf_teleop {
namespace wrapper {

/// The publishers of one input topic (`joy` or `pose`), told apart by caller id (roscpp's
/// MessageEvent names each message's publisher), and the one the vehicle flies on. ROS 1 lets
/// any node publish on any topic: without this a second gamepad on `joy` or a second mocap
/// bridge on `pose` is flown message by message, mixed with the first.
///
/// Policy (FlightSupervisor policy (h) takes count()):
///  * A publisher is present while its last message is younger than window_s.
///  * Unbound (DISARMED): every message is used; more than one present publisher refuses arming.
///  * bind() (at arming): to the publisher of the latest message. Bound, only that publisher's
///    messages are used; any other present publisher is an intruder, its messages ignored
///    (reported as an ERROR by the node). Losing the bound publisher is that input's ordinary
///    loss (the joystick- or pose-lost failsafe): its place is never handed to another.
///  * unbind() (DISARMED again): every publisher counts again.
/// Time is an argument (any clock that does not stand still; the node uses the steady clock).
/// No ROS: the node converts.
class InputSource {
 public:
  /// What to do with a message.
  enum class Verdict {
    kUse,            ///< Unbound, or from the bound publisher.
    kIgnore,         ///< From an intruder already reported.
    kIgnoreNewcomer  ///< From an intruder not reported since it (re)appeared: report it once.
  };

  /// window_s > 0 [s].
  explicit InputSource(double window_s);

  /// A message from `publisher` (its caller id) at time t_s [s].
  Verdict accept(const std::string& publisher, double t_s);

  /// Publishers present at t_s.
  int count(double t_s) const;

  /// Their names, in the order they first published.
  std::vector<std::string> present(double t_s) const;

  /// Present publishers other than the bound one (empty while unbound).
  std::vector<std::string> intruders(double t_s) const;

  /// Binds to the publisher of the latest message (nothing if none yet).
  void bind();
  void unbind();
  bool bound() const { return bound_ >= 0; }
  /// The bound publisher's name ("" while unbound).
  std::string boundTo() const;
  /// Messages ignored since construction.
  long ignored() const { return ignored_; }

 private:
  struct Publisher {
    std::string name;
    double last_s = 0.0;
    bool reported = false;  ///< Reported as an intruder since it (re)appeared.
  };
  bool isPresent(const Publisher& p, double t_s) const { return t_s - p.last_s < window_s_; }

  double window_s_;
  std::vector<Publisher> publishers_;
  int latest_ = -1;  ///< Index of the latest message's publisher.
  int bound_ = -1;
  long ignored_ = 0;
};

/// "a, b and c" ("" for none): publisher names for a status reason.
std::string joinNames(const std::vector<std::string>& names);

}  // namespace wrapper
}  // namespace cbf_teleop
