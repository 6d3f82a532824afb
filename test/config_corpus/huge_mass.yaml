# Mass 1e300: no thrust holds it
# expect: vehicle.thrust_map.pwm_max: the thrust at pwm_max cannot hold the vehicle's weight
vehicle:
  mass_kg: 1.0e300
