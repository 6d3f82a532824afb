# Logitech F310 in DirectInput mode ("D" switch) under the ROS `joy` driver: axes 0 LX, 1 LY,
# 2 RX, 3 RY (stick up and stick left are +1); buttons 0 X, 1 A, 2 B, 3 Y, 4 LB, 5 RB, 6 LT,
# 7 RT, 8 Back, 9 Start. Same layout and limits as xbox360.yaml.
joystick:
  name: f310_directinput
  roll_axis: 2
  roll_sign: -1
  pitch_axis: 3
  pitch_sign: 1
  yaw_rate_axis: 0
  yaw_rate_sign: 1
  thrust_axis: 1
  thrust_sign: 1
  max_roll_deg: 30.0
  max_pitch_deg: 30.0
  max_yaw_rate_dps: 200.0
  deadzone: 0.0
  thrust_zero_below: 0.0
  thrust_pwm_min_flying: 0.0
  thrust_pwm_max: 60000.0
  thrust_exponent: 1.0
  arm_button: 9            # Start
  disarm_button: 8         # Back
  emergency_button: 2      # B
