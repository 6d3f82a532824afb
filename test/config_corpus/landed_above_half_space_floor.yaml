# Landed_height_m above a half-space floor at 0.3 m
# expect: supervisor.landed_height_m: must be below the lowest floor of the scenario (0.3 m)
supervisor:
  landed_height_m: 0.3
scenario:
  constraints:
    - {type: box, name: box, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: half_space, name: floor, normal: [0, 0, 2], offset_m: 0.6}
