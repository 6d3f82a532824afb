# A wall 1e308 m away
# expect: scenario.wall.offset_m: offset_m / |normal| must be finite and within +-100 m
scenario:
  constraints:
    - {type: box, name: box, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: half_space, name: wall, normal: [1, 0, 0], offset_m: -1.0e308}
