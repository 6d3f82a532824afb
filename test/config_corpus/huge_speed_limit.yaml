# A speed limit of 1e300 m/s
# expect: scenario.speed_limit.max_horizontal_speed_mps: must be in (0, 20]
scenario:
  constraints:
    - {type: box, name: box, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: speed_limit, name: speed_limit, max_horizontal_speed_mps: 1.0e300, rate_per_s: 2.0}
