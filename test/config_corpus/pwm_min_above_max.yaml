# Pwm_min above pwm_max
# expect: vehicle.thrust_map.pwm_max: must be greater than pwm_min
vehicle:
  thrust_map:
    pwm_min: 50000.0
    pwm_max: 40000.0
