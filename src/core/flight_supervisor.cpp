// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/flight_supervisor.h"

#include <algorithm>
#include <cmath>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/param_range.h"

namespace cbf_teleop {
namespace {

const char* poseLostMessage(const SupervisorInputs& in) {
  if (!in.estimator_initialized) return "failsafe: pose lost (estimator not initialised)";
  if (!finite(in.state)) return "failsafe: pose lost (non-finite state)";
  switch (in.last_pose_check) {
    case PoseCheck::kAccepted:
      break;
    case PoseCheck::kNonFinite:
      return "failsafe: pose lost (poses rejected: non-finite values)";
    case PoseCheck::kBadQuaternion:
      return "failsafe: pose lost (poses rejected: orientation not a unit quaternion)";
    case PoseCheck::kNotNewer:
      return "failsafe: pose lost (poses rejected: stamps not newer)";
    case PoseCheck::kJump:
      return "failsafe: pose lost (poses rejected: position jumps)";
    case PoseCheck::kAheadOfClock:
      return "failsafe: pose lost (poses rejected: stamps ahead of the clock)";
    case PoseCheck::kOrientationJump:
      return "failsafe: pose lost (poses rejected: orientation jumps)";
  }
  return "failsafe: pose lost (no fresh pose within pose_timeout_s)";
}

}  // namespace

std::vector<std::string> SupervisorParams::validate() const {
  std::vector<std::string> e;
  checkRange("pose_timeout_s", pose_timeout_s, openClosedRange(0.0, 1.0), &e);
  checkRange("coast_max_tilt_deg", coast_max_tilt_rad,
             openClosedRange(0.0, 60.0 * kDegToRad).shownIn(kRadToDeg, ""), &e);
  checkRange("joy_timeout_s", joy_timeout_s, openClosedRange(0.0, 2.0), &e);
  checkRange("descent_thrust_fraction", descent_thrust_fraction, openRange(0.0, 1.0), &e);
  checkRange("descent_duration_s", descent_duration_s, openClosedRange(0.0, 30.0), &e);
  checkRange("landing_speed_mps", landing_speed_mps, openClosedRange(0.0, 1.0), &e);
  checkRange("landing_speed_ramp_mps2", landing_speed_ramp_mps2, closedRange(0.0, 1.0), &e);
  if (!(closedRange(0.0, 1.0).contains(landing_max_speed_mps) &&
        landing_max_speed_mps >= landing_speed_mps)) {
    e.emplace_back("landing_max_speed_mps: must be in [landing_speed_mps, 1]");
  }
  checkRange("landing_velocity_gain_per_s", landing_velocity_gain_per_s, openClosedRange(0.0, 20.0),
             &e);
  checkRange("landing_max_tilt_deg", landing_max_tilt_rad,
             openClosedRange(0.0, 45.0 * kDegToRad).shownIn(kRadToDeg, ""), &e);
  checkRange("learning_time_constant_s", learning_time_constant_s, closedRange(0.0, 30.0), &e);
  checkRange("touchdown_wait_s", touchdown_wait_s, closedRange(0.0, 10.0), &e);
  checkRange("joy_lost_hold_s", joy_lost_hold_s, closedRange(0.0, 30.0), &e);
  checkRange("descent_speed_mps", descent_speed_mps, openClosedRange(0.0, 2.0), &e);
  checkRange("landed_height_m", landed_height_m, openClosedRange(0.0, 2.0), &e);
  checkRange("descent_timeout_s", descent_timeout_s, openClosedRange(0.0, 60.0), &e);
  // The height hold's poles (roots of s² + kd s + kp) must stay slow against the 10 Hz slowest
  // control rate and the attitude loop: kp ≤ 100 (10 rad/s), kd ≤ 20.
  checkRange("hold_kp_per_s2", hold_kp_per_s2, openClosedRange(0.0, 100.0), &e);
  checkRange("hold_kd_per_s", hold_kd_per_s, openClosedRange(0.0, 20.0), &e);
  if (!openRange(0.0, kGravity_mps2).contains(hold_max_accel_mps2)) {
    e.emplace_back("hold_max_accel_mps2: must be in (0, 9.81)");
  }
  checkRange("rectifier_failure_timeout_s", rectifier_failure_timeout_s, openClosedRange(0.0, 1.0),
             &e);
  for (const std::string& y : yaw_hold.validate()) e.push_back("yaw_hold." + y);
  checkRange("link_timeout_s", link_timeout_s, openClosedRange(0.0, 2.0), &e);
  checkRange("arm_thrust_slew_pwm_per_s", arm_thrust_slew_pwm_per_s, closedRange(1000.0, 1e6), &e);
  return e;
}

LandingParams SupervisorParams::landing() const {
  LandingParams p;
  p.start_speed_mps = landing_speed_mps;
  p.speed_ramp_mps2 = landing_speed_ramp_mps2;
  p.max_speed_mps = landing_max_speed_mps;
  p.velocity_gain_per_s = landing_velocity_gain_per_s;
  p.max_tilt_rad = landing_max_tilt_rad;
  p.max_vertical_accel_mps2 = hold_max_accel_mps2;
  return p;
}

LinkState judgeLink(const LinkObservation& link, double link_timeout_s) {
  if (!link.checked) return LinkState::kNotChecked;
  if (link.cmd_subscribers <= 0) return LinkState::kNoSubscriber;
  if (link.ready_required && !link.ready) return LinkState::kDriverNotReady;
  if (link.message_required) {
    if (!std::isfinite(link.message_age_s)) return LinkState::kNoDriverMessage;
    if (link.message_age_s > link_timeout_s) return LinkState::kDriverMessageStale;
  }
  return LinkState::kPresent;
}

const char* toString(LinkState state) {
  switch (state) {
    case LinkState::kPresent:
      return "present";
    case LinkState::kNotChecked:
      return "not checked";
    case LinkState::kNoSubscriber:
      return "cmd_vel has no subscriber (no driver, or it has not added the vehicle)";
    case LinkState::kDriverNotReady:
      return "the driver is still connecting (link_ready_service not answered yet)";
    case LinkState::kNoDriverMessage:
      return "no message from the driver yet (link_topic)";
    case LinkState::kDriverMessageStale:
      return "driver silent for longer than link_timeout_s (link_topic)";
  }
  return "unknown";
}

const char* toString(FlightMode mode) {
  switch (mode) {
    case FlightMode::kDisarmed:
      return "DISARMED";
    case FlightMode::kArmed:
      return "ARMED";
    case FlightMode::kFailsafe:
      return "FAILSAFE";
    case FlightMode::kEmergency:
      return "EMERGENCY";
  }
  return "UNKNOWN";
}

const char* toString(FailsafeCause cause) {
  switch (cause) {
    case FailsafeCause::kNone:
      return "none";
    case FailsafeCause::kPoseLost:
      return "pose lost";
    case FailsafeCause::kJoystickLost:
      return "joystick lost";
    case FailsafeCause::kRectifierFailed:
      return "rectifier failed";
    case FailsafeCause::kLinkLost:
      return "link lost";
    case FailsafeCause::kClockStalled:
      return "clock stalled";
  }
  return "unknown";
}

const char* toString(ArmRefusal refusal) {
  switch (refusal) {
    case ArmRefusal::kNone:
      return "none";
    case ArmRefusal::kEmergencyLatched:
      return "arm refused: emergency stop latched, restart the node";
    case ArmRefusal::kInFailsafe:
      return "arm refused: a failsafe is running, wait for it to end or disarm";
    case ArmRefusal::kChecksFailed:
      return "arm refused: start-up checks failed";
    case ArmRefusal::kDisarmHeld:
      return "arm refused: disarm button held";
    case ArmRefusal::kJoystickStale:
      return "arm refused: joystick stale";
    case ArmRefusal::kNoPose:
      return "arm refused: no pose (estimator not initialised)";
    case ArmRefusal::kPoseStale:
      return "arm refused: pose stale or invalid";
    case ArmRefusal::kThrustStickNotLow:
      return "arm refused: thrust stick not low";
    case ArmRefusal::kNoLink:
      return "arm refused: no link to the vehicle";
    case ArmRefusal::kThrustStickNotSeenLow:
      return "arm refused: thrust stick not seen at its bottom since the gamepad opened (pull it "
             "fully down once)";
    case ArmRefusal::kParametersChanged:
      return "arm refused: parameters changed since the launch loaded them (restart the launch)";
    case ArmRefusal::kClockStalled:
      return "arm refused: ROS time stands still while poses arrive (use_sim_time without a "
             "running /clock)";
    case ArmRefusal::kSeveralJoyPublishers:
      return "arm refused: more than one publisher on joy";
    case ArmRefusal::kSeveralPosePublishers:
      return "arm refused: more than one publisher on pose";
  }
  return "unknown";
}

const char* toString(SupervisorEvent event) {
  switch (event) {
    case SupervisorEvent::kArmed:
      return "armed";
    case SupervisorEvent::kArmRefused:
      return "arm refused";
    case SupervisorEvent::kDisarmedByButton:
      return "disarmed by button";
    case SupervisorEvent::kEmergency:
      return "emergency";
    case SupervisorEvent::kFailsafePoseLost:
      return "failsafe pose lost";
    case SupervisorEvent::kFailsafeJoystickLost:
      return "failsafe joystick lost";
    case SupervisorEvent::kFailsafeRectifierFailed:
      return "failsafe rectifier failed";
    case SupervisorEvent::kJoystickRecovered:
      return "joystick recovered";
    case SupervisorEvent::kDescentStarted:
      return "descent started";
    case SupervisorEvent::kLanded:
      return "landed";
    case SupervisorEvent::kDescentTimedOut:
      return "descent timed out";
    case SupervisorEvent::kDescentFinished:
      return "descent finished";
    case SupervisorEvent::kFailsafeLinkLost:
      return "failsafe link lost";
    case SupervisorEvent::kLinkBack:
      return "link back";
    case SupervisorEvent::kPoseBack:
      return "pose back";
    case SupervisorEvent::kFailsafeClockStalled:
      return "failsafe clock stalled";
  }
  return "unknown";
}

FlightSupervisor::FlightSupervisor(const SupervisorParams& params,
                                   const ThrustMapParams& thrust_map, double mass_kg,
                                   bool checks_ok)
    : params_(params),
      thrust_map_(thrust_map),
      mass_kg_(mass_kg),
      checks_ok_(checks_ok),
      yaw_hold_(params.yaw_hold) {
  const double weight_n = mass_kg_ * kGravity_mps2;
  hover_pwm_ = thrustToPwm(thrust_map_, weight_n);
  descent_pwm_ = thrustToPwm(thrust_map_, params_.descent_thrust_fraction * weight_n);
  if (!std::isfinite(descent_pwm_)) descent_pwm_ = 0.0;
  setReason();
}

void FlightSupervisor::addEvent(SupervisorEvent event, const char* message) {
  if (decision_.num_events >= kMaxSupervisorEvents) return;
  decision_.events[decision_.num_events++] = SupervisorEventRecord{event, message};
}

void FlightSupervisor::enterFailsafe(FailsafeCause cause, FailsafePhase phase,
                                     SupervisorEvent event, const char* message) {
  mode_ = FlightMode::kFailsafe;
  cause_ = cause;
  phase_ = phase;
  phase_start_s_ = t_s_;
  touchdown_ = false;
  landing_on_poses_ = !decision_.coasting && decision_.pose_fresh;
  addEvent(event, message);
}

void FlightSupervisor::enterDisarmed(SupervisorEvent event, const char* message) {
  mode_ = FlightMode::kDisarmed;
  cause_ = FailsafeCause::kNone;
  phase_ = FailsafePhase::kNone;
  addEvent(event, message);
}

ArmRefusal FlightSupervisor::armRefusal(const JoystickReading& reading,
                                        const SupervisorInputs& inputs) const {
  if (mode_ == FlightMode::kEmergency) return ArmRefusal::kEmergencyLatched;
  if (mode_ == FlightMode::kFailsafe) return ArmRefusal::kInFailsafe;
  if (!checks_ok_) return ArmRefusal::kChecksFailed;
  if (inputs.sources.parameters_changed) return ArmRefusal::kParametersChanged;
  if (reading.disarm) return ArmRefusal::kDisarmHeld;
  if (!decision_.joystick_fresh) return ArmRefusal::kJoystickStale;
  if (inputs.sources.clock_stalled) return ArmRefusal::kClockStalled;
  if (!inputs.estimator_initialized) return ArmRefusal::kNoPose;
  if (!decision_.pose_fresh || decision_.coasting) return ArmRefusal::kPoseStale;
  if (!linkPresent(decision_.link)) return ArmRefusal::kNoLink;
  if (inputs.sources.joy_publishers > 1) return ArmRefusal::kSeveralJoyPublishers;
  if (inputs.sources.pose_publishers > 1) return ArmRefusal::kSeveralPosePublishers;
  if (!reading.thrust_stick_low) return ArmRefusal::kThrustStickNotLow;
  if (!thrust_seen_low_) return ArmRefusal::kThrustStickNotSeenLow;
  return ArmRefusal::kNone;
}

bool FlightSupervisor::onGround(const VehicleState& state, double descent_speed_mps) const {
  // Below landed_height_m a descent that has stopped is on the ground; one still sinking at its
  // speed is not there yet (cutting the motors then drops it the rest of the way).
  return state.position_m.z() < params_.landed_height_m &&
         state.velocity_mps.z() > -0.5 * descent_speed_mps;
}

double FlightSupervisor::heightPdPwm(double z_ref_m, double vz_ref_mps,
                                     const VehicleState& state) const {
  const double a_z = params_.hold_kp_per_s2 * (z_ref_m - state.position_m.z()) +
                     params_.hold_kd_per_s * (vz_ref_mps - state.velocity_mps.z());
  const double limit = params_.hold_max_accel_mps2;
  // Level attitude: the whole thrust is vertical, F = m(g + a_z) > 0 since limit < g.
  const double thrust_n = mass_kg_ * (kGravity_mps2 + std::clamp(a_z, -limit, limit));
  return thrustToPwm(thrust_map_, thrust_n);
}

void FlightSupervisor::setReason() {
  const char* reason = "disarmed";
  switch (mode_) {
    case FlightMode::kDisarmed:
      reason = "disarmed";
      break;
    case FlightMode::kArmed:
      reason = decision_.coasting
                   ? "armed, coasting through a mocap gap (pilot's tilt capped, no yaw)"
                   : "armed";
      break;
    case FlightMode::kEmergency:
      reason = "emergency stop latched: restart the node";
      break;
    case FlightMode::kFailsafe:
      switch (cause_) {
        case FailsafeCause::kJoystickLost:
          reason = phase_ == FailsafePhase::kHold ? "failsafe: joystick lost, holding height"
                                                  : "failsafe: joystick lost, descending";
          break;
        case FailsafeCause::kRectifierFailed:
          reason = "failsafe: rectifier failed, landing on the estimate";
          break;
        case FailsafeCause::kLinkLost:
          reason = "failsafe: link lost, open-loop descent; disarms when the link returns";
          break;
        case FailsafeCause::kClockStalled:
          reason = "failsafe: ROS time stands still while poses arrive, open-loop descent";
          break;
        case FailsafeCause::kPoseLost:
        case FailsafeCause::kNone:
          reason = decision_.coasting || !decision_.pose_fresh
                       ? "failsafe: pose lost, landing on the model (braking, level, descending)"
                       : "failsafe: pose lost, landing on the poses that came back";
          break;
      }
      break;
  }
  decision_.mode = mode_;
  decision_.cause = cause_;
  decision_.phase = phase_;
  decision_.reason = reason;
}

const SupervisorDecision& FlightSupervisor::preStep(double t_s, const SupervisorInputs& inputs) {
  advanceTime(t_s);
  beginDecision();
  const JoystickEvents joystick = readJoystick(inputs);
  judgeLinkAndPose(inputs);
  applyButtons(joystick);
  superviseFlight(inputs, joystick.new_valid);
  handleArmRequest(joystick.arm_edge, inputs);
  if (mode_ == FlightMode::kDisarmed) decision_.not_ready = armRefusal(joystick_, inputs);
  setModeCommand(inputs);
  if (!decision_.rectify) failing_ = false;
  setReason();
  finalGuard();
  return decision_;
}

void FlightSupervisor::advanceTime(double t_s) {
  if (!std::isfinite(t_s)) return;
  t_s_ = has_time_ ? std::max(t_s, t_s_) : t_s;
  if (!has_time_) relaxed_window_start_s_ = t_s_;
  has_time_ = true;
}

void FlightSupervisor::beginDecision() {
  SupervisorDecision& d = decision_;
  d.command = CrazyflieCommand{};
  d.rectify = false;
  d.just_armed = false;
  d.arm_refusal = ArmRefusal::kNone;
  d.joystick_rejected = false;
  d.joystick_error = JoystickError::kNone;
  d.qp_relaxed = false;
  d.rectifier_failed = false;
  d.not_ready = ArmRefusal::kNone;
  d.thrust_slew_limited = false;
  d.pilot_tilt_capped = false;
  d.num_events = 0;

  if (t_s_ - relaxed_window_start_s_ >= 1.0) {
    relaxed_last_second_ = relaxed_in_window_;
    relaxed_in_window_ = 0;
    relaxed_window_start_s_ = t_s_;
  }
  d.relaxed_steps_last_second = relaxed_last_second_;
}

FlightSupervisor::JoystickEvents FlightSupervisor::readJoystick(const SupervisorInputs& inputs) {
  // Only valid messages refresh the age and carry the arm button (policy (d)).
  SupervisorDecision& d = decision_;
  JoystickEvents events;
  if (inputs.joystick != nullptr) {
    const JoystickReading& r = *inputs.joystick;
    // Emergency and disarm act from any message, even one with broken sticks (policy (d)).
    events.emergency_request = r.emergency;
    events.disarm_request = r.disarm;
    if (!r.valid) {
      d.joystick_rejected = true;
      d.joystick_error = r.error;
    } else {
      const double receive_s =
          std::isfinite(inputs.joystick_receive_s) ? inputs.joystick_receive_s : t_s_;
      // Policy (g): the first message of a gamepad session only sets the baseline.
      const bool same_session = has_joystick_ && receive_s - joystick_s_ <= params_.joy_timeout_s;
      if (!same_session) thrust_seen_low_ = false;
      events.arm_edge = same_session && r.arm && !joystick_.arm;
      joystick_ = r;
      joystick_s_ = receive_s;
      has_joystick_ = true;
      events.new_valid = true;
    }
  }
  d.joystick_age_s = has_joystick_ ? t_s_ - joystick_s_ : std::numeric_limits<double>::infinity();
  d.joystick_fresh = has_joystick_ && d.joystick_age_s <= params_.joy_timeout_s;
  // A stale joystick may be a gamepad that is being reopened, and `joy` reports 0.0 for every
  // axis after a reopen until it moves: only a reading at the stick's bottom since then counts.
  if (!d.joystick_fresh) thrust_seen_low_ = false;
  if (events.new_valid && joystick_.thrust_stick_bottom) thrust_seen_low_ = true;
  d.thrust_stick_seen_low = thrust_seen_low_;
  return events;
}

void FlightSupervisor::judgeLinkAndPose(const SupervisorInputs& inputs) {
  SupervisorDecision& d = decision_;
  d.link = judgeLink(inputs.link, params_.link_timeout_s);
  // A pose stamped far in the future means the clocks disagree, and then staleness cannot be
  // judged: it counts as not fresh too.
  d.pose_fresh = inputs.estimator_initialized &&
                 std::fabs(inputs.pose_age_s) <= params_.pose_timeout_s && finite(inputs.state);
  d.coasting = inputs.estimator_initialized && inputs.state.coasting;
  // A state to land on: the estimator has a pose (initialised or not) and the state is finite.
  has_state_ = std::isfinite(inputs.pose_age_s) && finite(inputs.state);
  state_ = inputs.state;
  disturbance_mps2_ = inputs.disturbance_mps2;
}

void FlightSupervisor::applyButtons(const JoystickEvents& joystick) {
  if (joystick.emergency_request && mode_ != FlightMode::kEmergency) {
    mode_ = FlightMode::kEmergency;
    cause_ = FailsafeCause::kNone;
    phase_ = FailsafePhase::kNone;
    addEvent(SupervisorEvent::kEmergency, "emergency button: zero thrust latched until restart");
  }
  if (joystick.disarm_request && (mode_ == FlightMode::kArmed || mode_ == FlightMode::kFailsafe)) {
    enterDisarmed(SupervisorEvent::kDisarmedByButton, "disarmed by the disarm button");
  }
}

void FlightSupervisor::superviseFlight(const SupervisorInputs& inputs, bool joystick_message) {
  if (superviseLink() || superviseClock(inputs)) return;
  if (mode_ == FlightMode::kArmed) {
    superviseArmed(inputs);
  } else if (mode_ == FlightMode::kFailsafe) {
    advanceFailsafe(inputs, joystick_message);
  }
}

bool FlightSupervisor::superviseLink() {
  const bool link_present = linkPresent(decision_.link);
  const bool link_failsafe = mode_ == FlightMode::kFailsafe && cause_ == FailsafeCause::kLinkLost;
  if (link_failsafe && link_present) {
    enterDisarmed(SupervisorEvent::kLinkBack,
                  "link back during the link-lost failsafe: disarmed (zero thrust), arm again");
    return true;
  }
  if (!link_present && !link_failsafe &&
      (mode_ == FlightMode::kArmed || mode_ == FlightMode::kFailsafe)) {
    enterFailsafe(FailsafeCause::kLinkLost, FailsafePhase::kDescent,
                  SupervisorEvent::kFailsafeLinkLost,
                  "failsafe: link to the vehicle lost, open-loop descent (disarms when the link "
                  "returns)");
    return true;
  }
  return false;
}

bool FlightSupervisor::superviseClock(const SupervisorInputs& inputs) {
  if (!inputs.sources.clock_stalled) return false;
  if (mode_ != FlightMode::kArmed &&
      !(mode_ == FlightMode::kFailsafe && cause_ == FailsafeCause::kJoystickLost)) {
    return false;
  }
  enterFailsafe(FailsafeCause::kClockStalled, FailsafePhase::kDescent,
                SupervisorEvent::kFailsafeClockStalled,
                "failsafe: ROS time stands still while poses keep arriving (simulated time "
                "whose /clock stopped?), open-loop descent");
  return true;
}

void FlightSupervisor::superviseArmed(const SupervisorInputs& inputs) {
  if (!decision_.pose_fresh) {
    enterFailsafe(FailsafeCause::kPoseLost, FailsafePhase::kDescent,
                  SupervisorEvent::kFailsafePoseLost, poseLostMessage(inputs));
  } else if (!decision_.joystick_fresh) {
    hold_z_m_ = inputs.state.position_m.z();
    enterFailsafe(FailsafeCause::kJoystickLost, FailsafePhase::kHold,
                  SupervisorEvent::kFailsafeJoystickLost,
                  "failsafe: joystick lost (no valid message within joy_timeout_s), holding "
                  "height");
  }
}

void FlightSupervisor::advanceFailsafe(const SupervisorInputs& inputs, bool joystick_message) {
  const bool lands =
      cause_ == FailsafeCause::kPoseLost || cause_ == FailsafeCause::kRectifierFailed;
  if (cause_ == FailsafeCause::kJoystickLost) {
    advanceJoystickLost(inputs, joystick_message);
  } else if (lands && has_state_) {
    advanceLanding(inputs);
  } else if (t_s_ - phase_start_s_ >= params_.descent_duration_s) {
    enterDisarmed(SupervisorEvent::kDescentFinished,
                  "failsafe: open-loop descent finished (descent_duration_s), disarmed");
  }
}

void FlightSupervisor::advanceLanding(const SupervisorInputs& inputs) {
  const VehicleState& s = inputs.state;
  const bool on_poses = decision_.pose_fresh && !decision_.coasting;
  if (on_poses && !landing_on_poses_ && cause_ == FailsafeCause::kPoseLost) {
    addEvent(SupervisorEvent::kPoseBack, "failsafe: poses back, landing on them");
  }
  landing_on_poses_ = on_poses;
  const bool low = s.position_m.z() < params_.landed_height_m;
  if (on_poses) touchdown_ = false;
  if (on_poses && onGround(s, params_.landing_speed_mps)) {
    enterDisarmed(SupervisorEvent::kLanded,
                  "failsafe: landed (z below landed_height_m, descent stopped), disarmed");
  } else if (!on_poses && low && !touchdown_) {
    touchdown_ = true;
    touchdown_s_ = t_s_;
  } else if (!on_poses && touchdown_ && t_s_ - touchdown_s_ >= params_.touchdown_wait_s) {
    enterDisarmed(SupervisorEvent::kDescentFinished,
                  "failsafe: landed on the model (touchdown_wait_s after its height fell below "
                  "landed_height_m), disarmed");
  } else if (t_s_ - phase_start_s_ >= params_.descent_timeout_s) {
    enterDisarmed(SupervisorEvent::kDescentTimedOut,
                  "failsafe: landing timed out (descent_timeout_s), disarmed");
  }
}

void FlightSupervisor::advanceJoystickLost(const SupervisorInputs& inputs, bool joystick_message) {
  if (!decision_.pose_fresh) {
    enterFailsafe(FailsafeCause::kPoseLost, FailsafePhase::kDescent,
                  SupervisorEvent::kFailsafePoseLost, poseLostMessage(inputs));
  } else if (phase_ == FailsafePhase::kHold) {
    if (joystick_message) {
      mode_ = FlightMode::kArmed;
      cause_ = FailsafeCause::kNone;
      phase_ = FailsafePhase::kNone;
      addEvent(SupervisorEvent::kJoystickRecovered,
               "joystick back during the height hold: armed again");
    } else if (t_s_ - phase_start_s_ >= params_.joy_lost_hold_s) {
      phase_ = FailsafePhase::kDescent;
      phase_start_s_ = t_s_;
      addEvent(SupervisorEvent::kDescentStarted,
               "failsafe: joystick still lost after joy_lost_hold_s, descending");
    }
  } else if (onGround(inputs.state, params_.descent_speed_mps)) {
    enterDisarmed(SupervisorEvent::kLanded,
                  "failsafe: landed (z below landed_height_m, descent stopped), disarmed");
  } else if (t_s_ - phase_start_s_ >= params_.descent_timeout_s) {
    enterDisarmed(SupervisorEvent::kDescentTimedOut,
                  "failsafe: descent timed out (descent_timeout_s), disarmed");
  }
}

void FlightSupervisor::handleArmRequest(bool arm_edge, const SupervisorInputs& inputs) {
  if (!arm_edge || mode_ == FlightMode::kArmed) return;
  SupervisorDecision& d = decision_;
  d.arm_refusal = armRefusal(joystick_, inputs);
  if (d.arm_refusal != ArmRefusal::kNone) {
    addEvent(SupervisorEvent::kArmRefused, toString(d.arm_refusal));
    return;
  }
  mode_ = FlightMode::kArmed;
  cause_ = FailsafeCause::kNone;
  phase_ = FailsafePhase::kNone;
  d.just_armed = true;
  slew_active_ = true;
  slew_pwm_ = 0.0;
  slew_s_ = t_s_;
  failing_ = false;
  yaw_hold_.reset();
  addEvent(SupervisorEvent::kArmed, "armed");
}

void FlightSupervisor::setModeCommand(const SupervisorInputs& inputs) {
  if (mode_ == FlightMode::kArmed) {
    setArmedCommand(inputs.state);
  } else if (mode_ == FlightMode::kFailsafe) {
    setFailsafeCommand(inputs);
  }
}

double FlightSupervisor::yawRate(const VehicleState& state, double stick_yaw_rate_radps) {
  // Coasting, the yaw is the last measured one: a yaw hold on it would turn the vehicle, and a
  // turn the mapping cannot see rotates every later command.
  if (decision_.coasting) return 0.0;
  return yaw_hold_.update(t_s_, state.yaw_rad, stick_yaw_rate_radps);
}

void FlightSupervisor::setArmedCommand(const VehicleState& state) {
  CrazyflieCommand& c = decision_.command;
  c = joystick_.pilot;
  c.yaw_rate_radps = yawRate(state, joystick_.pilot.yaw_rate_radps);
  if (decision_.coasting) {
    const double cap = params_.coast_max_tilt_rad;
    decision_.pilot_tilt_capped = std::fabs(c.roll_rad) > cap || std::fabs(c.pitch_rad) > cap;
    c.roll_rad = std::clamp(c.roll_rad, -cap, cap);
    c.pitch_rad = std::clamp(c.pitch_rad, -cap, cap);
  }
  slewArmThrust(&c);
  decision_.rectify = true;
}

void FlightSupervisor::slewArmThrust(CrazyflieCommand* command) {
  if (!slew_active_) return;
  const double cap_pwm = slew_pwm_ + params_.arm_thrust_slew_pwm_per_s * (t_s_ - slew_s_);
  if (command->thrust_pwm > cap_pwm) {
    command->thrust_pwm = cap_pwm;
    decision_.thrust_slew_limited = true;
  }
  slew_pwm_ = command->thrust_pwm;
  slew_s_ = t_s_;
  if (command->thrust_pwm >= hover_pwm_) slew_active_ = false;
}

void FlightSupervisor::setFailsafeCommand(const SupervisorInputs& inputs) {
  CrazyflieCommand& c = decision_.command;
  const VehicleState& state = inputs.state;
  if (cause_ == FailsafeCause::kPoseLost || cause_ == FailsafeCause::kRectifierFailed) {
    c = landing(state, inputs.disturbance_mps2, t_s_ - phase_start_s_);
    return;
  }
  if (cause_ != FailsafeCause::kJoystickLost) {
    // Policy (e): zero for a link nobody hears or one that is being set up.
    if (cause_ != FailsafeCause::kLinkLost || decision_.link == LinkState::kDriverMessageStale) {
      c.thrust_pwm = descent_pwm_;
    }
    return;
  }
  const double since = std::max(0.0, t_s_ - phase_start_s_);
  const bool descent = phase_ == FailsafePhase::kDescent;
  const double z_ref = descent ? hold_z_m_ - params_.descent_speed_mps * since : hold_z_m_;
  const double vz_ref = descent ? -params_.descent_speed_mps : 0.0;
  c.yaw_rate_radps = yawRate(state, 0.0);
  c.thrust_pwm = heightPdPwm(z_ref, vz_ref, state);
  decision_.rectify = !descent;
}

CrazyflieCommand FlightSupervisor::landing(const VehicleState& state,
                                           const Eigen::Vector3d& disturbance,
                                           double landing_s) const {
  if (!has_state_) return CrazyflieCommand{0.0, 0.0, 0.0, descent_pwm_};
  return landingCommand(params_.landing(), LearnedVehicle::fromDisturbance(mass_kg_, disturbance),
                        thrust_map_, state, landing_s);
}

const SupervisorDecision& FlightSupervisor::postStep(const RectifierResult* result) {
  SupervisorDecision& d = decision_;
  if (!d.rectify) {
    finalGuard();
    return d;
  }
  const bool usable =
      result != nullptr && result->input_valid &&
      (result->qp.status == QpStatus::kOptimal || result->qp.status == QpStatus::kRelaxed) &&
      finite(result->command);
  if (usable) {
    failing_ = false;
    d.command = result->command;
    if (result->qp.status == QpStatus::kRelaxed) {
      d.qp_relaxed = true;
      ++relaxed_in_window_;
    }
  } else {
    // A single bad step must not fly the pilot's unchecked command: the landing's (braking,
    // level, descending gently if it lasts); a lasting failure becomes a failsafe.
    d.rectifier_failed = true;
    d.command = landing(state_, disturbance_mps2_, 0.0);
    if (!failing_) {
      failing_ = true;
      failing_since_s_ = t_s_;
    }
    if (t_s_ - failing_since_s_ >= params_.rectifier_failure_timeout_s) {
      failing_ = false;
      enterFailsafe(FailsafeCause::kRectifierFailed, FailsafePhase::kDescent,
                    SupervisorEvent::kFailsafeRectifierFailed,
                    "failsafe: rectifier unusable for rectifier_failure_timeout_s, open-loop "
                    "descent");
      d.rectify = false;
      setReason();
    }
  }
  finalGuard();
  return d;
}

void FlightSupervisor::finalGuard() {
  CrazyflieCommand& c = decision_.command;
  if (mode_ == FlightMode::kDisarmed || mode_ == FlightMode::kEmergency) {
    c = CrazyflieCommand{};
    return;
  }
  if (!std::isfinite(c.roll_rad)) c.roll_rad = 0.0;
  if (!std::isfinite(c.pitch_rad)) c.pitch_rad = 0.0;
  if (!std::isfinite(c.yaw_rate_radps)) c.yaw_rate_radps = 0.0;
  if (!std::isfinite(c.thrust_pwm)) c.thrust_pwm = descent_pwm_;
  c.thrust_pwm = std::clamp(c.thrust_pwm, 0.0, thrust_map_.pwm_max);
  if (c.thrust_pwm < kFirmwareThrustDeadbandPwm) c.thrust_pwm = 0.0;
}

}  // namespace cbf_teleop
