// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/training/rumble_cue.h"

#include <algorithm>
#include <cmath>

namespace cbf_teleop {
namespace training {

std::vector<std::string> RumbleParams::validate() const {
  std::vector<std::string> e;
  if (!enabled) return e;
  if (!(full_scale_mps2 > 0.0 && full_scale_mps2 <= 20.0)) {
    e.emplace_back("full_scale_mps2: must be in (0, 20]");
  }
  if (!(max_rate_hz > 0.0 && max_rate_hz <= 50.0))
    e.emplace_back("max_rate_hz: must be in (0, 50]");
  if (!(min_change >= 0.0 && min_change <= 0.5)) e.emplace_back("min_change: must be in [0, 0.5]");
  if (!(refresh_s > 0.0 && refresh_s <= 5.0)) e.emplace_back("refresh_s: must be in (0, 5]");
  return e;
}

double RumbleCue::target(FlightMode mode, double deviation_mps2) const {
  if (!params_.enabled || mode != FlightMode::kArmed || !std::isfinite(deviation_mps2) ||
      deviation_mps2 <= threshold_mps2_) {
    return 0.0;
  }
  return std::min(1.0, deviation_mps2 / params_.full_scale_mps2);
}

RumbleCommand RumbleCue::update(double t_s, FlightMode mode, double deviation_mps2) {
  RumbleCommand out;
  out.intensity = target(mode, deviation_mps2);
  if (!has_sent_) {
    out.send = true;
  } else if (out.intensity == 0.0) {
    out.send = sent_ != 0.0;  // stop at once
  } else {
    const double since_s = t_s - last_send_s_;
    const bool allowed = !(since_s < 1.0 / params_.max_rate_hz);
    const bool changed = std::abs(out.intensity - sent_) >= params_.min_change || sent_ == 0.0;
    out.send = allowed && (changed || !(since_s < params_.refresh_s));
  }
  if (out.send) {
    has_sent_ = true;
    sent_ = out.intensity;
    last_send_s_ = t_s;
  }
  return out;
}

}  // namespace training
}  // namespace cbf_teleop
