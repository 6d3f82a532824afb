# A tilt limit the thrust cannot hover at
# expect: vehicle.thrust_map.pwm_max: the thrust at pwm_max cannot hold the vehicle's weight at max_tilt_deg
vehicle:
  max_tilt_deg: 60.0
  thrust_map:
    pwm_max: 30000.0
