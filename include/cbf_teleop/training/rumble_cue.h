// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <string>
#include <vector>

#include "cbf_teleop/core/flight_supervisor.h"

namespace cbf_teleop {
namespace training {

/// The haptic cue "the rectifier is holding you": gamepad rumble proportional to ‖û − u‖ while
/// the rectifier overrides the pilot. Off unless enabled. Not a safety value: it only tells.
struct RumbleParams {
  bool enabled = false;
  /// ‖û − u‖ [m/s²] that gives full rumble, in (0, 20] and above the override threshold; the
  /// intensity is ‖û − u‖ / this, capped at 1.
  double full_scale_mps2 = 0.0;
  /// At most this many feedback messages per second [Hz], in (0, 50]; a fall to zero is sent
  /// at once (it cannot repeat faster than the rises it ends).
  double max_rate_hz = 0.0;
  /// Smallest change of intensity worth a message, in [0, 0.5].
  double min_change = 0.0;
  /// A non-zero intensity is sent again at least this often [s], in (0, 5]: joystick_node lets
  /// a rumble fade out after 1 s without feedback, so that a cue never outlives its sender.
  double refresh_s = 0.0;

  /// Every violated rule as "key: rule" (empty when valid); not checked when not enabled.
  std::vector<std::string> validate() const;
};

/// What to send this step.
struct RumbleCommand {
  bool send = false;       ///< Publish `intensity` now.
  double intensity = 0.0;  ///< In [0, 1].
};

/// Rate-limited rumble from steps. Zero in every mode but ARMED (DISARMED, a failsafe, the
/// emergency stop: the pilot is not flying then) and whenever not enabled. No allocation.
class RumbleCue {
 public:
  /// No rumble at or below threshold_mps2 = ‖û − u‖ [m/s²]: RoundParams::override_threshold_mps2,
  /// so the pad rumbles on exactly the steps the training log counts as overridden.
  /// Preconditions: params.validate() is empty, 0 < threshold_mps2 < full_scale_mps2.
  RumbleCue(const RumbleParams& params, double threshold_mps2)
      : params_(params), threshold_mps2_(threshold_mps2) {}

  /// The cue at t_s [s] (non-decreasing) for a step in `mode` whose rectifier changed the
  /// pilot's acceleration by deviation_mps2 = ‖û − u‖ (0 when it did not run). The first call
  /// always sends (a zero, unless overriding), so a rumble left by an earlier run stops.
  RumbleCommand update(double t_s, FlightMode mode, double deviation_mps2);

  /// The intensity ‖û − u‖ asks for in `mode`, before rate limiting.
  double target(FlightMode mode, double deviation_mps2) const;
  /// The intensity last sent.
  double sent() const { return sent_; }

 private:
  RumbleParams params_;
  double threshold_mps2_;
  bool has_sent_ = false;
  double sent_ = 0.0;
  double last_send_s_ = 0.0;
};

}  // namespace training
}  // namespace cbf_teleop
