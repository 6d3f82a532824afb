# A negative axis index
# expect: joystick.thrust_axis: must be
joystick:
  thrust_axis: -1
