# A joystick axis deleted
# expect: joystick.thrust_axis: required (an integer), missing
joystick:
  thrust_axis: ~
