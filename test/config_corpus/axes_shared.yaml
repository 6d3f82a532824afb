# Roll and pitch on one axis
# expect: joystick.roll_axis: roll_axis, pitch_axis, yaw_rate_axis and thrust_axis must be distinct
joystick:
  pitch_axis: 3
