// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cbf_teleop/core/command.h"
#include "cbf_teleop/core/joystick_map.h"
#include "cbf_teleop/core/landing.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/core/state_estimator.h"
#include "cbf_teleop/core/thrust_map.h"
#include "cbf_teleop/core/yaw_hold.h"

namespace cbf_teleop {

/// Timeouts, failsafe manoeuvres and the yaw hold of the flight supervisor. These are safety
/// values: none has a default, validate() rejects the zero-initialised struct.
struct SupervisorParams {
  /// No accepted pose for longer than this [s] (StateEstimator::ageS) is the pose-lost
  /// failsafe, in (0, 1]. Shorter gaps are coasted (StateEstimatorParams::coast_after_s);
  /// loadNodeConfig() requires it ≤ estimator.max_gap_s, so the estimator keeps its velocity
  /// through every gap the node coasts and into the landing.
  double pose_timeout_s = 0.0;
  /// While the state coasts (VehicleState::coasting), the pilot's roll and pitch are clamped to
  /// this [rad], in (0, 60°], and the yaw rate is zero (the yaw the world-frame mapping uses is
  /// the last measured one). The rectifier keeps its own limits, so it can still brake.
  double coast_max_tilt_rad = 0.0;
  /// No valid joystick message for this long [s] counts as lost, in (0, 2]. The ROS `joy` driver
  /// publishes only on change unless its `autorepeat_rate` is set, so the README requires
  /// autorepeat_rate ≥ 20 Hz and this timeout must be well above 1/autorepeat_rate.
  double joy_timeout_s = 0.0;
  /// Open-loop descent thrust (the link-lost failsafe, and a landing whose state is not finite)
  /// as a fraction of the hover thrust m·g [N] (not of the hover PWM; the map of eq. (13)
  /// converts it), in (0, 1). The level vehicle then accelerates downwards at (1 − fraction)·g:
  /// 0.85 gives 1.47 m/s².
  double descent_thrust_fraction = 0.0;
  /// Length of the open-loop descent [s] before the motors stop, in (0, 30]. Choose it so that
  /// the vehicle is on the ground by then from the highest allowed altitude.
  double descent_duration_s = 0.0;
  /// The landing of the pose-lost and rectifier-failed failsafes (landingCommand(); it limits
  /// |a_z| to hold_max_accel_mps2 as the joystick-lost descent): its descent speed starts at
  /// landing_speed_mps, in (0, 1], and grows by landing_speed_ramp_mps2, in [0, 1], up to
  /// landing_max_speed_mps, in [landing_speed_mps, 1]; the gain of its velocity law [1/s], in
  /// (0, 20], and its largest tilt [rad], in (0, 45°].
  double landing_speed_mps = 0.0;
  double landing_speed_ramp_mps2 = 0.0;
  double landing_max_speed_mps = 0.0;
  double landing_velocity_gain_per_s = 0.0;
  double landing_max_tilt_rad = 0.0;
  /// The vehicle the coast and the landing fly (LearnedVehicle) is the rectifier's d̂ averaged
  /// exponentially over this [s], in [0, 30] (0: d̂ itself), each axis shrunk towards zero by
  /// m²/(m² + s²), m the average and s² its spread: a steady bias (trim, wind, a thrust map that
  /// is off) is flown, one that swings with the pilot's manoeuvres (the observer's own error
  /// under stick slams) mostly not. Until the vehicle has flown this long above landed_height_m
  /// since arming (the observer learns nothing on the ground), d̂ itself. SupervisedRectifier
  /// does this and hands the result in SupervisorInputs::disturbance_mps2.
  double learning_time_constant_s = 0.0;
  /// A landing without a fresh pose (coasting) stops the motors this long [s] after the
  /// coasting height fell below landed_height_m, in [0, 10]: the margin for a model that
  /// descends slower than it believes.
  double touchdown_wait_s = 0.0;
  /// Joystick lost: hold the height this long [s] before descending, in [0, 30].
  double joy_lost_hold_s = 0.0;
  double descent_speed_mps = 0.0;  ///< Joystick lost: descent speed of the reference [m/s], (0, 2].
  /// Joystick lost: z below this [m, world] = landed, (0, 2]; loadNodeConfig() also requires it
  /// below the scenario's lowest floor (lowestFloor_m()).
  double landed_height_m = 0.0;
  /// Joystick lost: the descent ends (motors off) after this long [s] even if z never fell below
  /// landed_height_m, in (0, 60].
  double descent_timeout_s = 0.0;
  /// Height PD: a_z = kp·(z_ref − z) + kd·(vz_ref − vz); [1/s²], in (0, 100].
  double hold_kp_per_s2 = 0.0;
  double hold_kd_per_s = 0.0;  ///< [1/s], in (0, 20].
  /// |a_z| of the height PD is clamped to this [m/s²], in (0, g): the thrust stays positive.
  double hold_max_accel_mps2 = 0.0;
  /// A rectifier failure (see FlightSupervisor) lasting this long [s] starts the rectifier
  /// failsafe, in (0, 1].
  double rectifier_failure_timeout_s = 0.0;
  YawHoldParams yaw_hold;  ///< The paper's yaw PID (Sec. IV).
  /// A configured driver topic (LinkObservation::message_required) silent for longer than this
  /// [s] counts as no link, in (0, 2].
  double link_timeout_s = 0.0;
  /// After arming, the pilot's thrust may rise at most this fast [PWM/s], in [1000, 1e6], until
  /// it first reaches the hover thrust (the vehicle is then flying and the limit ends): no step
  /// jumps from 0 to cruise, however late after arming the stick moves (a `joy` axis that
  /// reported 0.0 until it first moved, a stick bumped at the arm press). Falls are not limited.
  /// 60000 takes a Crazyflie from 0 to hover (about 36000-42000) in 0.6-0.7 s.
  double arm_thrust_slew_pwm_per_s = 0.0;

  /// Every violated rule, as "key: rule" (empty when valid); yaw_hold's keys get "yaw_hold.".
  std::vector<std::string> validate() const;

  /// The landing's parameters (landing_*, hold_max_accel_mps2).
  LandingParams landing() const;
};

/// What the node is doing.
enum class FlightMode : std::uint8_t {
  kDisarmed = 0,  ///< Zero thrust, continuously (also releases the firmware's thrust lock).
  kArmed,         ///< The rectified pilot command.
  kFailsafe,      ///< A failsafe manoeuvre; see FailsafeCause.
  kEmergency,     ///< Zero thrust, latched until the node restarts.
};

/// Why the supervisor is in kFailsafe.
enum class FailsafeCause : std::uint8_t {
  kNone = 0,
  kPoseLost,         ///< Landing on the estimate, coasting on the model (policy (a)).
  kJoystickLost,     ///< Height hold, then closed-loop descent, then disarmed.
  kRectifierFailed,  ///< Landing on the estimate (like kPoseLost), then disarmed.
  /// The link to the vehicle went away (see LinkState): open-loop descent thrust while the
  /// driver is only silent (zero to one that is gone or connecting, policy (e)), DISARMED after
  /// descent_duration_s or at once when the link comes back, so a vehicle that reconnects never
  /// gets a flying command.
  kLinkLost,
  /// ROS time stands still while poses keep arriving (InputSources::clock_stalled): the poses'
  /// age cannot be judged. Open-loop descent like kPoseLost, timed on the step clock (which then
  /// runs on the steady clock), then DISARMED.
  kClockStalled,
};

/// Phase of a failsafe.
enum class FailsafePhase : std::uint8_t {
  kNone = 0,
  kHold,     ///< kJoystickLost only: holding the height measured at the loss.
  kDescent,  ///< Descending (the landing for kPoseLost/kRectifierFailed, PD for kJoystickLost).
};

/// Why an arm request (arm button edge) was refused, in the order the checks run.
enum class ArmRefusal : std::uint8_t {
  kNone = 0,
  kEmergencyLatched,   ///< The emergency stop is latched until restart.
  kInFailsafe,         ///< A failsafe is running; wait for it to end, or disarm.
  kChecksFailed,       ///< The start-up checks given to the constructor failed.
  kDisarmHeld,         ///< The disarm button is held in the same message.
  kJoystickStale,      ///< No valid joystick message within joy_timeout_s.
  kNoPose,             ///< The estimator is not initialised.
  kPoseStale,          ///< Pose older than pose_timeout_s, coasting, or a non-finite state.
  kThrustStickNotLow,  ///< The thrust stick must be at zero thrust.
  kNoLink,             ///< No link to the vehicle (LinkState other than kPresent/kNotChecked).
  /// The thrust stick has not been seen at its bottom (kThrustStickBottom) since the gamepad
  /// (re)opened, i.e. since the joystick was last stale: `joy` reports 0.0 for an axis until it
  /// moves, so "low" alone is no evidence of where the stick is.
  kThrustStickNotSeenLow,
  /// The parameters differ from those the launch loaded (a respawn after `rosparam set`).
  kParametersChanged,
  kClockStalled,           ///< ROS time stands still while poses arrive (see kClockStalled).
  kSeveralJoyPublishers,   ///< More than one publisher on joy (InputSources::joy_publishers).
  kSeveralPosePublishers,  ///< More than one publisher on pose.
};

/// What rectifier_node sees of the radio link each step (crazyflie_server subscribes to cmd_vel
/// when its vehicle is added; with logging on it publishes e.g. `rssi` on every radio ack).
struct LinkObservation {
  /// False: no link check (simulations, bags recorded before it): the link counts as present.
  bool checked = false;
  int cmd_subscribers = 0;        ///< Subscribers of cmd_vel.
  bool message_required = false;  ///< A driver topic is configured and must be fresh.
  /// Time since the driver topic's last message in this link session [s] (∞ if none yet).
  double message_age_s = std::numeric_limits<double>::infinity();
  /// A readiness probe is configured: a service the driver answers only once it forwards
  /// cmd_vel (crazyflie_server serves its vehicle's services from the loop that starts after
  /// "Ready", but subscribes to cmd_vel and publishes rssi while it is still connecting).
  bool ready_required = false;
  /// The probe was answered since cmd_vel last gained its subscriber (this link session).
  bool ready = false;
};

/// The link as judged from a LinkObservation.
enum class LinkState : std::uint8_t {
  kPresent = 0,         ///< Checked and present.
  kNotChecked,          ///< Not checked; counts as present.
  kNoSubscriber,        ///< cmd_vel has no subscriber: no driver, or it has not added the vehicle.
  kDriverNotReady,      ///< The readiness probe has not been answered: the driver is connecting.
  kNoDriverMessage,     ///< The required driver topic has not published yet in this session.
  kDriverMessageStale,  ///< The required driver topic is silent for longer than link_timeout_s.
};

/// Judges a link observation: kNotChecked unless `checked`; then kNoSubscriber without a cmd_vel
/// subscriber; then, with ready_required, kDriverNotReady until `ready`; then, with
/// message_required, kNoDriverMessage for an infinite (or NaN) age and kDriverMessageStale for an
/// age > link_timeout_s [s]; else kPresent.
LinkState judgeLink(const LinkObservation& link, double link_timeout_s);

/// True for kPresent and kNotChecked.
inline bool linkPresent(LinkState state) {
  return state == LinkState::kPresent || state == LinkState::kNotChecked;
}

/// Things that happened in a step, one each time they happen (the node logs each once).
enum class SupervisorEvent : std::uint8_t {
  kArmed = 0,                ///< DISARMED → ARMED; the node must reset the rectifier.
  kArmRefused,               ///< See SupervisorDecision::arm_refusal.
  kDisarmedByButton,         ///< ARMED/FAILSAFE → DISARMED by the disarm button.
  kEmergency,                ///< → EMERGENCY; the node calls crazyflie_ros' `emergency` service.
  kFailsafePoseLost,         ///< → FAILSAFE kPoseLost.
  kFailsafeJoystickLost,     ///< → FAILSAFE kJoystickLost (hold).
  kFailsafeRectifierFailed,  ///< → FAILSAFE kRectifierFailed.
  kJoystickRecovered,        ///< FAILSAFE kJoystickLost hold → ARMED.
  kDescentStarted,           ///< FAILSAFE kJoystickLost hold → descent.
  kLanded,                   ///< A descent or landing reached the ground (measured) → DISARMED.
  kDescentTimedOut,          ///< A descent or landing hit descent_timeout_s → DISARMED.
  /// An open-loop descent ran descent_duration_s, or a landing without a fresh pose ran
  /// touchdown_wait_s past the ground → DISARMED.
  kDescentFinished,
  kFailsafeLinkLost,      ///< ARMED/FAILSAFE → FAILSAFE kLinkLost.
  kLinkBack,              ///< The link came back during FAILSAFE kLinkLost → DISARMED.
  kPoseBack,              ///< Fresh poses again during a pose-lost landing: it lands on them.
  kFailsafeClockStalled,  ///< ARMED/FAILSAFE → FAILSAFE kClockStalled.
};

/// Static names for logs and status messages (modes in capitals: DISARMED, ARMED, ...).
const char* toString(FlightMode mode);
const char* toString(FailsafeCause cause);
const char* toString(ArmRefusal refusal);
const char* toString(SupervisorEvent event);
const char* toString(LinkState state);

/// One event with its log text (a static string).
struct SupervisorEventRecord {
  SupervisorEvent event = SupervisorEvent::kArmed;
  const char* message = "";
};

/// The Crazyflie firmware treats a thrust command of 1..999 as 0; the supervisor sends exactly 0
/// below it, so what the status says is what the motors get.
constexpr double kFirmwareThrustDeadbandPwm = 1000.0;

/// At most this many events per step (more cannot happen; extra ones would be dropped).
constexpr int kMaxSupervisorEvents = 4;

/// Where the inputs come from and the time they run on, as the node sees them: one publisher
/// per input, a running clock, the parameters the launch loaded. The defaults raise nothing (a
/// replay or simulation that knows none of it).
struct InputSources {
  /// Distinct publishers on joy (the node: heard within the last second, or connected if more
  /// are; 0: none). More than one refuses arming; while ARMED the node ignores every publisher
  /// but the one armed on.
  int joy_publishers = 1;
  int pose_publishers = 1;  ///< The same for pose.
  /// ROS time stands still while poses keep arriving (StepClock::stalled()): refuses arming, and
  /// ARMED or a joystick-lost failsafe → FAILSAFE kClockStalled.
  bool clock_stalled = false;
  /// The parameters differ from those the launch loaded (node respawned after `rosparam set`):
  /// refuses arming until the launch is restarted.
  bool parameters_changed = false;
};

/// What the node hands the supervisor each timer step.
struct SupervisorInputs {
  /// The joystick message received since the last step, decoded by mapJoystick(), or null; an
  /// invalid one still carries its emergency and disarm buttons. (With a latest-only queue the
  /// node should OR the button flags of messages it overwrote, so a short press is not lost.)
  const JoystickReading* joystick = nullptr;
  double joystick_receive_s = 0.0;     ///< Its receive time [s], on the clock of t_s.
  bool estimator_initialized = false;  ///< StateEstimator::initialized().
  /// StateEstimator::ageS(t_s) [s]: rejected poses do not refresh it, so an estimator that
  /// rejects everything makes the pose stale within pose_timeout_s.
  double pose_age_s = std::numeric_limits<double>::infinity();
  PoseCheck last_pose_check = PoseCheck::kAccepted;  ///< For the log text only.
  VehicleState state;    ///< StateEstimator::predict(t_s), when initialised.
  LinkObservation link;  ///< The radio link; the default (not checked) counts as present.
  /// What the vehicle does beyond its commands, as the rectifier's disturbance observer learned
  /// it (RectifierResult::disturbance_mps2 since arming, averaged over
  /// SupervisorParams::learning_time_constant_s) [m/s², world]: the landing flies the vehicle
  /// it describes (LearnedVehicle), i.e. the hover thrust and trim it learned.
  Eigen::Vector3d disturbance_mps2 = Eigen::Vector3d::Zero();
  InputSources sources;  ///< Publishers, clock and parameters; the default raises nothing.
};

/// One step's decision. After preStep(): `command` is what the rectifier gets when `rectify`,
/// else the final command. After postStep(): `command` is final.
struct SupervisorDecision {
  FlightMode mode = FlightMode::kDisarmed;
  FailsafeCause cause = FailsafeCause::kNone;
  FailsafePhase phase = FailsafePhase::kNone;
  const char* reason = "disarmed";  ///< Static text: mode and cause.
  /// Always finite, thrust in [0, thrust_map.pwm_max]; exactly zero in DISARMED and EMERGENCY.
  CrazyflieCommand command;
  bool rectify = false;     ///< Pass `command` through Rectifier::step this step.
  bool just_armed = false;  ///< Armed in this step: call Rectifier::reset() before step().
  ArmRefusal arm_refusal = ArmRefusal::kNone;  ///< Set in the step an arm request was refused.
  bool joystick_rejected = false;  ///< This step's message was invalid (log, throttled).
  JoystickError joystick_error = JoystickError::kNone;
  bool joystick_fresh = false;  ///< A valid message within joy_timeout_s.
  double joystick_age_s = std::numeric_limits<double>::infinity();  ///< [s]
  bool pose_fresh = false;  ///< Initialised, age ≤ pose_timeout_s, finite state.
  bool coasting = false;    ///< Initialised and the state coasts on the model (VehicleState).
  bool pilot_tilt_capped = false;     ///< The pilot's roll or pitch was clamped while coasting.
  bool qp_relaxed = false;            ///< The rectifier's QP was infeasible and relaxed (kRelaxed).
  bool rectifier_failed = false;      ///< The rectifier's result was unusable; substituted.
  int relaxed_steps_last_second = 0;  ///< kRelaxed steps in the last complete 1 s window.
  LinkState link = LinkState::kNotChecked;  ///< This step's link.
  /// The thrust stick was seen at its bottom since the gamepad (re)opened (see
  /// ArmRefusal::kThrustStickNotSeenLow).
  bool thrust_stick_seen_low = false;
  /// In DISARMED: what an arm press would get now (kNone = ready), so the status can say what
  /// is missing before anyone presses; kNone in the other modes.
  ArmRefusal not_ready = ArmRefusal::kNone;
  bool thrust_slew_limited = false;  ///< The pilot's thrust was held back by the post-arm slew.
  int num_events = 0;
  std::array<SupervisorEventRecord, kMaxSupervisorEvents> events{};
};

/// The mode machine and failsafe policy of rectifier_node: a pure function of time-stamped
/// inputs (no clock, no I/O, no allocation, no exceptions after construction). The node does
///
///   const SupervisorDecision& pre = supervisor.preStep(t, inputs);
///   if (pre.just_armed) rectifier.reset();
///   if (pre.rectify) rectifier.step(pre.command, inputs.state, t, &result);
///   const SupervisorDecision& out = supervisor.postStep(pre.rectify ? &result : nullptr);
///   publish(out.command);  log(out.events); if kEmergency: call the `emergency` service.
///
/// Policies (each tested in test_flight_supervisor.cpp):
///  * Start: DISARMED, zero thrust every step (the firmware's thrust lock needs a 0 first).
///  * Buttons: the first valid message only sets the arm button's baseline. Emergency held (in
///    any message, valid or not) → EMERGENCY from any mode, zero thrust latched; nothing leaves
///    it. Disarm held (in any message) → DISARMED at once from ARMED or FAILSAFE. Arm press (edge
///    between valid messages) in DISARMED → ARMED with just_armed, unless refused (ArmRefusal,
///    checked in its order); the yaw hold is reset to its setpoint then.
///  * ARMED: the latest valid pilot command with its yaw rate replaced by the yaw hold
///    (stick centred: PID to the setpoint; deflected: the stick's rate), rectified.
///  * Coasting (VehicleState::coasting: a gap in the poses longer than the estimator's
///    coast_after_s, shorter than pose_timeout_s): in any mode the yaw rate is zero and the yaw
///    hold is not updated (the yaw is the last measured one); in ARMED the pilot's roll and pitch
///    are clamped to ±coast_max_tilt_rad; the rectifier judges the barriers with the state's
///    margin. Arming needs a pose that is not coasting.
///  * (a) Pose lost while ARMED (not initialised, age > pose_timeout_s or a non-finite state), or
///    in a joystick-lost failsafe → FAILSAFE kPoseLost: the landing (landingCommand()) on the
///    state, which coasts on the model while there are no poses: brake to rest, level against
///    the learned disturbance (SupervisorInputs::disturbance_mps2), the hover thrust it implies,
///    descend at the landing's speed; zero yaw rate, not rectified (the floor barrier would stop
///    the landing above the ground; the braking keeps it inside the walls, which the braking
///    barrier's curve guarantees from every state it allowed). It ends DISARMED: with a measured
///    pose, once z < landed_height_m and the descent has stopped (vz > −landing_speed_mps/2: on
///    the ground) (kLanded); coasting, touchdown_wait_s after the coasting height fell below
///    landed_height_m (kDescentFinished); or after descent_timeout_s (kDescentTimedOut). Fresh
///    poses again do not end it (kPoseBack once): it lands on them. With a non-finite state:
///    level, zero yaw rate, thrust descent_thrust_fraction·m·g, for descent_duration_s.
///  * (b) Joystick lost while ARMED with a good pose (no valid message for joy_timeout_s) →
///    FAILSAFE kJoystickLost. Hold: level, yaw hold with the stick centred, height PD to the z
///    measured at the loss (vz_ref = 0), thrust F = m(g + a_z), rectified, for joy_lost_hold_s.
///    A valid message arriving during the hold → ARMED again (no rectifier reset). Then the
///    descent: z_ref falls at descent_speed_mps from the held height, vz_ref = −descent_speed_mps,
///    same PD, NOT rectified (the box's floor barrier would stop the landing above the ground; the
///    attitude stays level), joystick ignored, until on the ground (z < landed_height_m and
///    vz > −descent_speed_mps/2: the descent has stopped) or descent_timeout_s, then DISARMED.
///  * (c) Rectifier: kOptimal → its command. kRelaxed (infeasible, minimum violation within the
///    input limits) → its command, qp_relaxed set and counted. Unusable (no result, input_valid
///    false, kInfeasible, kIterationLimit, kInvalidInput or a non-finite command) → that step:
///    the landing's command on the state (with a non-finite state: level, zero yaw rate, the
///    open-loop descent thrust); rectifier_failed set. Unusable results for
///    rectifier_failure_timeout_s in a row → FAILSAFE kRectifierFailed: the landing of (a).
///  * (d) An invalid joystick message is ignored (sticks and arm button) and does not refresh the
///    joystick age, so a persistently bad joystick leads to (b); joystick_rejected is set for the
///    log. Its emergency and disarm buttons act: an emergency request is never dropped.
///    Between messages, and over rejected ones, ARMED flies the last valid command until
///    joy_timeout_s.
///  * (e) The link (judgeLink()) is needed to arm (kNoLink). Lost in ARMED or any other failsafe
///    → FAILSAFE kLinkLost: level, zero yaw rate, not rectified, for descent_duration_s, then
///    DISARMED; a link that comes back during it → DISARMED at once (kLinkBack), so a vehicle
///    that reconnects (its firmware cut the motors 2 s after the last setpoint, and
///    crazyflie_server's own zero setpoints released its thrust lock) gets zero thrust, never
///    the armed command or a failsafe's. The thrust is the open-loop descent thrust only while
///    the link is kDriverMessageStale (a driver that went quiet may still be heard); in every
///    other state it is zero: nobody hears it (kNoSubscriber), or a driver is connecting
///    (kDriverNotReady, kNoDriverMessage) and may forward what it queued once it is ready, so
///    the first command a new link forwards is zero and the first thrust after it comes
///    through the post-arm slew (f).
///  * (f) Arming needs the thrust stick low now and seen at its bottom since the gamepad opened
///    (the joystick was last stale); after arming the pilot's thrust rises at most at
///    arm_thrust_slew_pwm_per_s until it first reaches hoverPwm(), falls unlimited.
///  * (g) A gamepad session: valid messages no more than joy_timeout_s apart. The first valid
///    message of a session (a gamepad reopened or replugged) only sets the arm button's
///    baseline, like the first message ever: a Start held through a replug never arms.
///  * (h) InputSources: more than one publisher on joy or pose, a stalled clock or changed
///    parameters refuse arming (kSeveralJoyPublishers, kSeveralPosePublishers, kClockStalled,
///    kParametersChanged); a stalled clock in ARMED or a joystick-lost failsafe → FAILSAFE
///    kClockStalled (open-loop descent for descent_duration_s, as the link-lost one).
///  * Every command is finite with thrust in [0, pwm_max] (a final guard replaces a non-finite
///    angle by 0 and a non-finite thrust by the descent thrust in the flying modes), and a
///    thrust below the firmware's dead band (kFirmwareThrustDeadbandPwm) is sent as 0.
class FlightSupervisor {
 public:
  /// Preconditions: params.validate() and thrust_map.validate() are empty, mass_kg > 0 and the
  /// map reaches m·g. checks_ok = false (a failed start-up check) refuses every arm request.
  FlightSupervisor(const SupervisorParams& params, const ThrustMapParams& thrust_map,
                   double mass_kg, bool checks_ok);

  /// First half of a step at t_s [s] (non-decreasing; non-finite repeats the previous time):
  /// buttons, timeouts, mode transitions and the command to rectify or send.
  const SupervisorDecision& preStep(double t_s, const SupervisorInputs& inputs);

  /// Second half: takes the rectifier's result for this step's command (null when
  /// decision.rectify was false or the rectifier was not run) and fixes the final command.
  const SupervisorDecision& postStep(const RectifierResult* result);

  FlightMode mode() const { return mode_; }
  const SupervisorDecision& decision() const { return decision_; }
  double hoverPwm() const { return hover_pwm_; }      ///< PWM of m·g by eq. (13).
  double descentPwm() const { return descent_pwm_; }  ///< PWM of the open-loop descent.
  const YawHold& yawHold() const { return yaw_hold_; }

 private:
  /// What this step's joystick message asks for (readJoystick()).
  struct JoystickEvents {
    bool new_valid = false;          ///< A valid message arrived.
    bool arm_edge = false;           ///< Arm pressed since the previous valid message.
    bool emergency_request = false;  ///< From any message, valid or not.
    bool disarm_request = false;     ///< From any message, valid or not.
  };

  // The phases of preStep(), in their order.
  /// Takes t_s as the step time unless it is non-finite or earlier than the previous one.
  void advanceTime(double t_s);
  /// Clears the per-step outputs and rolls the one-second window of relaxed QP steps.
  void beginDecision();
  /// The joystick message: buttons, age, freshness and the thrust stick's bottom (policy (d), (f)).
  JoystickEvents readJoystick(const SupervisorInputs& inputs);
  /// This step's link state and whether the pose is fresh.
  void judgeLinkAndPose(const SupervisorInputs& inputs);
  /// Emergency (latched, from any mode) and disarm buttons.
  void applyButtons(const JoystickEvents& joystick);
  /// Failsafe entries and the progress of a running failsafe: link first, then the clock, then
  /// ARMED's pose and joystick, or the running failsafe's phases.
  void superviseFlight(const SupervisorInputs& inputs, bool joystick_message);
  /// Policy (e); true when it changed the mode (the rest of superviseFlight() is skipped).
  bool superviseLink();
  /// ROS time standing still while poses arrive, while ARMED or in the joystick-lost hold: the
  /// open-loop descent; true when it changed the mode.
  bool superviseClock(const SupervisorInputs& inputs);
  /// Policy (a) and (b): a lost pose or joystick while ARMED.
  void superviseArmed(const SupervisorInputs& inputs);
  /// The running failsafe's phases and its end.
  void advanceFailsafe(const SupervisorInputs& inputs, bool joystick_message);
  /// Policy (a): the landing's end on the ground, measured or coasting, or by timeout.
  void advanceLanding(const SupervisorInputs& inputs);
  /// Policy (b): hold, recovery, descent, landing, timeout; a lost pose ends it as (a).
  void advanceJoystickLost(const SupervisorInputs& inputs, bool joystick_message);
  /// An arm press outside ARMED: arms, or refuses with the first failed check.
  void handleArmRequest(bool arm_edge, const SupervisorInputs& inputs);
  /// The command of the mode (zero in DISARMED and EMERGENCY) and whether it is rectified.
  void setModeCommand(const SupervisorInputs& inputs);
  /// ARMED: the pilot's command with the yaw hold (or, coasting, no yaw and the tilt cap) and
  /// the post-arm thrust slew, rectified.
  void setArmedCommand(const VehicleState& state);
  /// Policy (f): caps the thrust until it first reaches hoverPwm() after arming.
  void slewArmThrust(CrazyflieCommand* command);
  /// FAILSAFE: the landing, the joystick-lost height PD, or the open-loop descent thrust.
  void setFailsafeCommand(const SupervisorInputs& inputs);
  /// The landing's command on `state`, landing_s [s] into it, or level at the open-loop descent
  /// thrust when there is no state to land on (no pose at all, or a non-finite state).
  CrazyflieCommand landing(const VehicleState& state, const Eigen::Vector3d& disturbance,
                           double landing_s) const;
  /// The yaw rate of the yaw hold for `stick`, or zero while coasting (no yaw hold update).
  double yawRate(const VehicleState& state, double stick_yaw_rate_radps);

  void addEvent(SupervisorEvent event, const char* message);
  void enterFailsafe(FailsafeCause cause, FailsafePhase phase, SupervisorEvent event,
                     const char* message);
  void enterDisarmed(SupervisorEvent event, const char* message);
  ArmRefusal armRefusal(const JoystickReading& reading, const SupervisorInputs& inputs) const;
  double heightPdPwm(double z_ref_m, double vz_ref_mps, const VehicleState& state) const;
  /// A measured state on the ground: below landed_height_m and no longer sinking at half the
  /// descent's speed [m/s].
  bool onGround(const VehicleState& state, double descent_speed_mps) const;
  void setReason();
  void finalGuard();

  SupervisorParams params_;
  ThrustMapParams thrust_map_;
  double mass_kg_;
  bool checks_ok_;
  double hover_pwm_ = 0.0;
  double descent_pwm_ = 0.0;
  YawHold yaw_hold_;

  FlightMode mode_ = FlightMode::kDisarmed;
  FailsafeCause cause_ = FailsafeCause::kNone;
  FailsafePhase phase_ = FailsafePhase::kNone;
  double phase_start_s_ = 0.0;
  double hold_z_m_ = 0.0;
  bool touchdown_ = false;         ///< Landing, coasting: the height fell below landed_height_m.
  double touchdown_s_ = 0.0;       ///< When.
  bool landing_on_poses_ = false;  ///< Landing on a measured (not coasting) state.
  bool has_state_ = false;         ///< This step's state can be landed on (see landing()).
  VehicleState state_;             ///< This step's state, for postStep()'s substitute.
  Eigen::Vector3d disturbance_mps2_ = Eigen::Vector3d::Zero();  ///< This step's.

  double t_s_ = 0.0;
  bool has_time_ = false;
  bool has_joystick_ = false;  ///< A valid reading has been received.
  JoystickReading joystick_;   ///< The latest valid reading.
  double joystick_s_ = 0.0;    ///< Its receive time.

  bool failing_ = false;  ///< In a streak of unusable rectifier results.
  double failing_since_s_ = 0.0;
  double relaxed_window_start_s_ = 0.0;
  int relaxed_in_window_ = 0;
  int relaxed_last_second_ = 0;

  bool thrust_seen_low_ = false;  ///< Since the joystick was last stale.
  bool slew_active_ = false;      ///< Post-arm thrust slew: from arming to the first hover thrust.
  double slew_pwm_ = 0.0;         ///< The slewed thrust of the previous ARMED step [PWM].
  double slew_s_ = 0.0;           ///< Its time [s].

  SupervisorDecision decision_;
};

}  // namespace cbf_teleop
