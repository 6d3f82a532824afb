# Landed_height_m 1.5 above the box floor (0.6 m): disarms mid-air
# expect: supervisor.landed_height_m: must be below the lowest floor of the scenario (0.6 m)
supervisor:
  landed_height_m: 1.5
