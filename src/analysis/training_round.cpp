// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/analysis/training_round.h"

#include <cmath>
#include <utility>

#include "cbf_teleop/analysis/flight_analysis.h"

namespace cbf_teleop {
namespace {

/// The round's end that an event of its last step says, or kInProgress.
RoundEnd endOf(SupervisorEvent event) {
  switch (event) {
    case SupervisorEvent::kDisarmedByButton:
      return RoundEnd::kDisarmed;
    case SupervisorEvent::kLanded:
      return RoundEnd::kLanded;
    case SupervisorEvent::kDescentTimedOut:
      return RoundEnd::kDescentTimedOut;
    case SupervisorEvent::kDescentFinished:
      return RoundEnd::kDescentFinished;
    case SupervisorEvent::kLinkBack:
      return RoundEnd::kLinkBack;
    case SupervisorEvent::kEmergency:
      return RoundEnd::kEmergency;
    default:
      return RoundEnd::kInProgress;
  }
}

/// The failsafe an event enters, or kNone.
FailsafeCause failsafeOf(SupervisorEvent event) {
  switch (event) {
    case SupervisorEvent::kFailsafePoseLost:
      return FailsafeCause::kPoseLost;
    case SupervisorEvent::kFailsafeJoystickLost:
      return FailsafeCause::kJoystickLost;
    case SupervisorEvent::kFailsafeRectifierFailed:
      return FailsafeCause::kRectifierFailed;
    case SupervisorEvent::kFailsafeLinkLost:
      return FailsafeCause::kLinkLost;
    default:
      return FailsafeCause::kNone;
  }
}

}  // namespace

std::vector<std::string> RoundParams::validate() const {
  std::vector<std::string> e;
  if (!(override_threshold_mps2 > 0.0 && override_threshold_mps2 <= 10.0)) {
    e.emplace_back("override_threshold_mps2: must be in (0, 10]");
  }
  if (!(airborne_above_arming_m > 0.0 && airborne_above_arming_m <= 1.0)) {
    e.emplace_back("airborne_above_arming_m: must be in (0, 1]");
  }
  if (!(entry_margin_m > 0.0 && entry_margin_m <= 0.5)) {
    e.emplace_back("entry_margin_m: must be in (0, 0.5]");
  }
  return e;
}

const char* toString(RoundEnd end) {
  switch (end) {
    case RoundEnd::kInProgress:
      return "in progress";
    case RoundEnd::kDisarmed:
      return "disarmed";
    case RoundEnd::kLanded:
      return "landed (joystick lost)";
    case RoundEnd::kDescentTimedOut:
      return "descent timed out (joystick lost)";
    case RoundEnd::kDescentFinished:
      return "failsafe descent finished";
    case RoundEnd::kLinkBack:
      return "link back after a link loss";
    case RoundEnd::kEmergency:
      return "emergency stop";
    case RoundEnd::kStopped:
      return "stopped while armed";
    case RoundEnd::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

int RoundStats::totalFailsafes() const {
  int n = 0;
  for (int count : failsafes) n += count;
  return n;
}

RoundTracker::RoundTracker(const RoundParams& params, std::vector<NamedBarrier> barriers)
    : params_(params), barriers_(std::move(barriers)) {
  if (barriers_.size() > static_cast<std::size_t>(kMaxBarriers)) barriers_.resize(kMaxBarriers);
}

void RoundTracker::begin(const SupervisedStep& step) {
  stats_ = RoundStats();
  stats_.round = ++rounds_;
  stats_.start_s = step.t_s;
  stats_.end_s = step.t_s;
  stats_.num_constraints = static_cast<int>(barriers_.size());
  expertise_.reset();
  has_arming_height_ = step.estimator_initialized;
  arming_height_m_ = step.state.position_m.z();
  last_t_s_ = step.t_s;
  last_mode_ = FlightMode::kDisarmed;
  last_airborne_ = false;
  last_violated_.fill(false);
  running_ = true;
}

void RoundTracker::accumulate(const SupervisedStep& step) {
  const SupervisorDecision& d = *step.decision;
  // The previous step's state holds until this one.
  const double dt = step.t_s > last_t_s_ ? step.t_s - last_t_s_ : 0.0;
  if (last_mode_ == FlightMode::kArmed) stats_.armed_s += dt;
  if (last_airborne_) stats_.airborne_s += dt;
  for (int i = 0; i < stats_.num_constraints; ++i) {
    if (last_violated_[i]) stats_.constraints[i].time_in_violation_s += dt;
  }

  ++stats_.steps;
  stats_.end_s = step.t_s;
  if (step.rectified && d.mode == FlightMode::kArmed) {
    const RectifierResult& r = *step.result;
    ++stats_.rectified_steps;
    const double deviation = (r.u_hat_mps2 - r.u_mps2).norm();
    if (std::isfinite(deviation)) {
      stats_.deviation_sum_mps2 += deviation;
      if (deviation > stats_.max_deviation_mps2) stats_.max_deviation_mps2 = deviation;
      if (deviation > params_.override_threshold_mps2) ++stats_.overridden_steps;
    }
    // As SupervisedRectifier accumulates the node's expertise.
    expertise_.add(step.t_s, r.pilot, r.rectified, r.u_mps2, r.u_hat_mps2);
    stats_.expertise = expertise_.value();
  }
  stats_.relaxed_steps += d.qp_relaxed ? 1 : 0;
  stats_.failed_steps += d.rectifier_failed ? 1 : 0;
  for (int k = 0; k < d.num_events; ++k) {
    const FailsafeCause cause = failsafeOf(d.events[k].event);
    if (cause != FailsafeCause::kNone) ++stats_.failsafes[static_cast<int>(cause)];
  }

  last_t_s_ = step.t_s;
  last_mode_ = d.mode;
  const bool judged = d.pose_fresh && step.estimator_initialized;
  last_airborne_ = judged && has_arming_height_ &&
                   step.state.position_m.z() > arming_height_m_ + params_.airborne_above_arming_m;
  if (!has_arming_height_ && judged) {
    has_arming_height_ = true;
    arming_height_m_ = step.state.position_m.z();
  }
  for (int i = 0; i < stats_.num_constraints; ++i) {
    ConstraintRound& c = stats_.constraints[i];
    last_violated_[i] = false;
    if (!judged) continue;
    const double h = barrierValueAt(barriers_[i].barrier, step.state);
    if (!std::isfinite(h)) continue;
    if (!c.engaged && h >= 0.0) c.engaged = true;
    if (!c.engaged) continue;
    if (!c.entered && h >= params_.entry_margin_m) c.entered = true;
    if ((c.entered || h < 0.0) && h < c.min_h) {
      c.min_h = h;
      c.min_h_t_s = step.t_s - stats_.start_s;
    }
    last_violated_[i] = h < 0.0;
  }
}

RoundUpdate RoundTracker::add(const SupervisedStep& step) {
  RoundUpdate update = RoundUpdate::kNone;
  if (step.just_armed) {
    if (running_) {
      stats_.end = RoundEnd::kStopped;
      previous_ = stats_;
      update = RoundUpdate::kRestarted;
    } else {
      update = RoundUpdate::kStarted;
    }
    begin(step);
  }
  if (!running_) return update;
  accumulate(step);
  const SupervisorDecision& d = *step.decision;
  if (d.mode == FlightMode::kDisarmed || d.mode == FlightMode::kEmergency) {
    RoundEnd end = d.mode == FlightMode::kEmergency ? RoundEnd::kEmergency : RoundEnd::kDisarmed;
    for (int k = 0; k < d.num_events; ++k) {
      const RoundEnd e = endOf(d.events[k].event);
      if (e != RoundEnd::kInProgress) end = e;
    }
    stats_.end = end;
    running_ = false;
    return RoundUpdate::kEnded;
  }
  return update;
}

bool RoundTracker::finish(RoundEnd end) {
  if (!running_) return false;
  stats_.end = end;
  running_ = false;
  return true;
}

}  // namespace cbf_teleop
