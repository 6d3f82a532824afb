# Landed_height_m 0.7 above the tube's floor (0.6 m)
# expect: supervisor.landed_height_m: must be below the lowest floor of the scenario (0.6 m)
supervisor:
  landed_height_m: 0.7
scenario:
  name: tube
  constraints:
    - {type: tube, name: tube, center_xy_m: [0, 0], inner_radius_m: 0.6, outer_radius_m: 0.8, z_min_m: 0.6, z_max_m: 1.0}
