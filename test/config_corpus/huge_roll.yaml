# Full-stick roll 1e300 deg
# expect: joystick.max_roll_deg: must be in (0, 60]
joystick:
  max_roll_deg: 1.0e300
