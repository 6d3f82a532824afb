# Minimum flying thrust above the maximum
# expect: joystick.thrust_pwm_min_flying: must be <= thrust_pwm_max
joystick:
  thrust_pwm_min_flying: 50000.0
  thrust_pwm_max: 40000.0
