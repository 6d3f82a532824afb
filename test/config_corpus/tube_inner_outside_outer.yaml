# The tube's inner wall outside its outer wall
# expect: scenario.tube.outer_radius_m: must be finite and greater than inner_radius_m
scenario:
  constraints:
    - {type: tube, name: tube, center_xy_m: [0, 0], inner_radius_m: 0.9, outer_radius_m: 0.8, z_min_m: 0.6, z_max_m: 1.0}
