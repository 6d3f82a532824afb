# An index that does not fit an int
# expect: joystick.roll_axis: must be an integer
joystick:
  roll_axis: 2147483648
