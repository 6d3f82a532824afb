# Xbox 360 pad, and a Logitech F310 in XInput mode ("X" switch), as the ROS `joy` driver
# reports them (stick up and stick left are +1). Follows crazyflie_demo's xbox360 teleop:
# right stick = roll/pitch (30 deg), left stick vertical = thrust (lower half = 0), left stick
# horizontal = yaw rate (200 deg/s). Buttons as in Crazyswarm's teleop.
# Run the joy driver with autorepeat_rate >= 20 (it sends nothing while the sticks are still).
joystick:
  name: xbox360
  roll_axis: 3             # right stick horizontal; stick right = roll right (positive roll)
  roll_sign: -1
  pitch_axis: 4            # right stick vertical; stick up = pitch forward (positive pitch)
  pitch_sign: 1
  yaw_rate_axis: 0         # left stick horizontal; stick left = counter-clockwise
  yaw_rate_sign: 1
  thrust_axis: 1           # left stick vertical
  thrust_sign: 1
  max_roll_deg: 30.0
  max_pitch_deg: 30.0
  max_yaw_rate_dps: 200.0
  deadzone: 0.0            # the joy driver applies its own (its parameter `deadzone`)
  thrust_zero_below: 0.0   # the lower half of the stick is zero thrust
  thrust_pwm_min_flying: 0.0
  thrust_pwm_max: 60000.0
  thrust_exponent: 1.0
  arm_button: 7            # Start
  disarm_button: 6         # Back
  emergency_button: 1      # B
