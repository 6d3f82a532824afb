# Button index 2147483647
# expect: joystick.emergency_button: must be
joystick:
  emergency_button: 2147483647
