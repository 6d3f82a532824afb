// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cbf_teleop/core/command.h"

namespace cbf_teleop {

/// A stick value may exceed ±1 by this much (calibration, the joy driver's rescaling) and is then
/// clamped to ±1; a larger magnitude makes the whole message invalid.
constexpr double kJoystickAxisTolerance = 1.05;

/// Largest axis or button index a mapping may use. The Linux joystick API counts axes and buttons
/// in a byte (JSIOCGAXES, JSIOCGBUTTONS), so no gamepad has more than 256 of either.
constexpr int kMaxJoystickIndex = 255;

/// The thrust stick counts as at its bottom when s = thrust_sign · axis ≤ this (the last 5 % of
/// its travel). The ROS `joy` driver reports 0.0 for an axis until it first moves, so only a
/// reading at the bottom proves where the stick is (FlightSupervisor's arming check).
constexpr double kThrustStickBottom = -0.9;

/// Gamepad → pilot command, as sensor_msgs/Joy carries it (ROS `joy` driver convention: every
/// axis in [−1, 1], stick left = +1 and stick up = +1, buttons 0/1).
///
/// With s = sign · axes[index] (clamped to [−1, 1]):
///  * roll, pitch, yaw rate: s → deadzone d: 0 for |s| ≤ d, else sign(s)·(|s| − d)/(1 − d) (so the
///    output is continuous and still reaches ±1), times max_roll_rad / max_pitch_rad /
///    max_yaw_rate_radps;
///  * thrust: 0 PWM for s ≤ thrust_zero_below, otherwise with x = (s − z)/(1 − z) ∈ (0, 1]
///    thrust_pwm_min_flying + (thrust_pwm_max − thrust_pwm_min_flying) · x^thrust_exponent.
/// Buttons: pressed when buttons[index] ≠ 0.
///
/// A zero-initialised struct fails validate() (indices −1, signs 0, limits 0); use
/// xbox360Mapping() or f310DirectInputMapping() as a starting point. validate() messages name the
/// YAML keys the wrapper loads (angles there in degrees, like RectifierParams).
struct JoystickMapping {
  int roll_axis = -1;      ///< Index into Joy.axes, in [0, kMaxJoystickIndex].
  int roll_sign = 0;       ///< +1 or −1: roll = roll_sign · axis · max_roll_rad.
  int pitch_axis = -1;     ///< Index into Joy.axes, in [0, kMaxJoystickIndex].
  int pitch_sign = 0;      ///< +1 or −1.
  int yaw_rate_axis = -1;  ///< Index into Joy.axes, in [0, kMaxJoystickIndex].
  int yaw_rate_sign = 0;   ///< +1 or −1; yaw rate counter-clockwise positive (REP-103).
  int thrust_axis = -1;    ///< Index into Joy.axes, in [0, kMaxJoystickIndex].
  int thrust_sign = 0;     ///< +1 or −1.

  double max_roll_rad = 0.0;        ///< Roll at full stick [rad], in (0, 60°].
  double max_pitch_rad = 0.0;       ///< Pitch at full stick [rad], in (0, 60°].
  double max_yaw_rate_radps = 0.0;  ///< Yaw rate at full stick [rad/s], in (0, 2π].
  /// Deadzone of the roll, pitch and yaw sticks, as a fraction of full deflection, in [0, 0.5].
  /// The joy driver applies its own (parameter `deadzone`, default 0.05) before this one.
  double deadzone = 0.0;

  /// Stick values s ≤ this give 0 PWM, in [−1, 1). Default 0: the lower half of the stick.
  double thrust_zero_below = 0.0;
  double thrust_pwm_min_flying = 0.0;  ///< PWM just above thrust_zero_below, [0, thrust_pwm_max].
  double thrust_pwm_max = 0.0;         ///< PWM at full stick, in (0, 60000].
  double thrust_exponent = 1.0;        ///< Shape of the thrust curve, in [0.2, 5]; 1 = linear.

  /// Index into Joy.buttons, in [0, kMaxJoystickIndex]; a press (edge) requests arming.
  int arm_button = -1;
  int disarm_button = -1;  ///< Index into Joy.buttons, in [0, kMaxJoystickIndex]; held = disarmed.
  int emergency_button = -1;  ///< The same; latches the emergency stop.

  /// Every violated rule, as "key: rule" (empty when valid): indices in [0, kMaxJoystickIndex],
  /// the four axes distinct, the three buttons distinct, signs ±1, the ranges above (all finite).
  std::vector<std::string> validate() const;

  /// Smallest Joy.axes length this mapping can read: 1 + the largest axis index (computed
  /// without overflow: INT_MAX for an index of INT_MAX, which validate() rejects).
  int requiredAxes() const;
  /// Smallest Joy.buttons length this mapping can read: 1 + the largest button index (as above).
  int requiredButtons() const;
};

/// crazyflie_demo's xbox360 teleop (crazyflie_ros, crazyflie_demo/launch/xbox360.launch, read by
/// crazyflie_demo/src/quadrotor_teleop.cpp: cmd_vel field = axes[param − 1] · *_velocity_max),
/// with the buttons of Crazyswarm's teleop (Xbox360Buttons: Red = B = 1 emergency, Back = 6,
/// Start = 7). Xbox 360 pad under the Linux xpad driver, as the ROS joy driver publishes it
/// (it negates the kernel's values: stick left = +1, stick up = +1):
/// axes 0 LX, 1 LY, 2 LT, 3 RX, 4 RY, 5 RT, 6–7 D-pad; buttons 0 A, 1 B, 2 X, 3 Y, 4 LB, 5 RB,
/// 6 Back, 7 Start, 8 Guide, 9 LS, 10 RS. A Logitech F310 switched to XInput ("X") mode is
/// driven by xpad too and has the same layout.
///
/// The launch file sets x_axis 5 (max 30), y_axis 4 (max −30), z_axis 2 (max 60000), yaw_axis 1
/// (max −200), so crazyflie_ros receives linear.x = 30·a4 [deg], linear.y = −30·a3 [deg],
/// linear.z = 60000·a1 [PWM, the server clamps negative values to 0], angular.z = −200·a0
/// [deg/s clockwise]. In CrazyflieCommand's SI/REP-103 terms:
///   pitch = +a4 · 30°           (right stick up = nose down = accelerate forward)
///   roll  = −a3 · 30°           (right stick right, a3 = −1: roll right, accelerates −y')
///   thrust = max(0, a1) · 60000 (left stick lower half = 0, full up = 60000)
///   yaw rate = +a0 · 200°/s     (left stick left, a0 = +1: counter-clockwise; crazyflie_ros
///                                counts clockwise positive, hence its −200)
/// Deadzone 0 (the joy driver's 0.05 already applies), linear thrust curve; arm 7, disarm 6,
/// emergency 1. Needs 5 axes and 8 buttons.
JoystickMapping xbox360Mapping();

/// Logitech F310 in DirectInput ("D") mode, Mode LED off, under the Linux hid driver and the ROS
/// joy driver: axes 0 LX, 1 LY, 2 RX, 3 RY, 4–5 D-pad; buttons 0 X, 1 A, 2 B, 3 Y, 4 LB, 5 RB,
/// 6 LT, 7 RT, 8 Back, 9 Start, 10 LS, 11 RS. The kernel reports HID sticks right/down positive
/// and the joy driver negates every axis, so the signs are those of the XInput layout: the same
/// functions and magnitudes as xbox360Mapping() on the same physical sticks, i.e.
///   pitch = +a3 · 30°, roll = −a2 · 30°, thrust = max(0, a1) · 60000, yaw rate = +a0 · 200°/s;
/// arm 9 (Start), disarm 8 (Back), emergency 2 (B). Needs 4 axes and 10 buttons.
/// Assumption (not measured here): with the Mode LED lit the pad swaps the left stick and the
/// D-pad; the README should tell the user to check with `rostopic echo joy`.
JoystickMapping f310DirectInputMapping();

/// Why a joystick message was rejected.
enum class JoystickError : std::uint8_t {
  kNone = 0,
  kTooFewAxes,      ///< Fewer than mapping.requiredAxes() axes.
  kTooFewButtons,   ///< Fewer than mapping.requiredButtons() buttons.
  kNonFiniteAxis,   ///< A mapped axis is NaN or ±∞.
  kAxisOutOfRange,  ///< A mapped axis has |value| > kJoystickAxisTolerance.
};

/// Short name of an error ("none", "too few axes", ...): a static string.
const char* toString(JoystickError error);

/// One decoded joystick message.
struct JoystickReading {
  bool valid = false;  ///< False: the sticks are unusable (`error`); the buttons are still read.
  JoystickError error = JoystickError::kNone;
  const char* message = "";  ///< Static text describing the error ("" if valid).
  int error_index = -1;      ///< The offending axis index, or −1.
  CrazyflieCommand pilot;    ///< Zero when invalid.
  /// The buttons are read even when the message is invalid (valid false: bad or missing axes),
  /// each one whose index is inside the message's button array: an emergency or disarm request
  /// must not be lost to a broken stick. FlightSupervisor acts on emergency and disarm of an
  /// invalid message, never on arm.
  bool arm = false;               ///< Arm button held.
  bool disarm = false;            ///< Disarm button held.
  bool emergency = false;         ///< Emergency button held.
  bool thrust_stick_low = false;  ///< pilot.thrust_pwm == 0 (stick at or below thrust_zero_below).
  /// The thrust stick at its bottom, s ≤ kThrustStickBottom: a value `joy` cannot make up.
  bool thrust_stick_bottom = false;
};

/// Decodes one sensor_msgs/Joy message (float32 axes, int32 buttons) with `mapping`.
/// Only the mapped axes are checked and used; other axes are ignored. Axes within
/// ±kJoystickAxisTolerance are clamped to ±1. An invalid message yields valid = false and a zero
/// command; its buttons are still read (JoystickReading::arm). Every index is checked against
/// the array it reads, so even a mapping that fails validate() reads nothing out of bounds
/// (the message is then invalid). `axes`/`buttons` point to num_axes/num_buttons values (may be
/// null when the count is 0). No allocation, no exceptions.
JoystickReading mapJoystick(const JoystickMapping& mapping, const float* axes, int num_axes,
                            const std::int32_t* buttons, int num_buttons);
/// mapJoystick() of a whole message's arrays (a sensor_msgs/Joy's axes and buttons).
JoystickReading mapJoystick(const JoystickMapping& mapping, const std::vector<float>& axes,
                            const std::vector<std::int32_t>& buttons);

/// The inverse of mapJoystick() for scripted pilots that publish `joy` like a gamepad: writes the
/// stick values that decode to `command` (roll, pitch, yaw rate clamped to their full-stick
/// values; thrust clamped to [0, thrust_pwm_max]) and the three buttons; every other axis and
/// button is set to 0. Thrust 0 is encoded as the stick fully down; a positive PWM below
/// thrust_pwm_min_flying decodes as (about) thrust_pwm_min_flying. Values in [−1, 1] as float.
/// Returns false (writing nothing) when num_axes < requiredAxes() or num_buttons <
/// requiredButtons(). Round trip: mapJoystick(encodeJoystick(c)) = c to float precision for any
/// c within the ranges. Precondition: mapping.validate() is empty.
bool encodeJoystick(const JoystickMapping& mapping, const CrazyflieCommand& command, bool arm,
                    bool disarm, bool emergency, float* axes, int num_axes, std::int32_t* buttons,
                    int num_buttons);

}  // namespace cbf_teleop
