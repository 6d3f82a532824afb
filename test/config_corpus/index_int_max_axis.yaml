# Axis index 2147483647 (1 + index overflowed: segfault on the first joy)
# expect: joystick.roll_axis: must be
joystick:
  roll_axis: 2147483647
