# An axis sign of 0
# expect: joystick.roll_sign: must be 1 or -1
joystick:
  roll_sign: 0
