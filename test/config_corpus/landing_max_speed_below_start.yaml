# A descent that would have to slow down to ramp up
# expect: supervisor.landing_max_speed_mps: must be in [landing_speed_mps, 1]
supervisor:
  landing_max_speed_mps: 0.1
