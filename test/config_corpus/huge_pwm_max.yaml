# Pwm_max 1e300
# expect: vehicle.thrust_map.pwm_max: must be at most
vehicle:
  thrust_map:
    pwm_max: 1.0e300
