# Scenario 2 of the paper: a virtual tube (annulus) about the z axis, eq. (17), with the box's
# z bounds.
scenario:
  name: tube
  constraints:
    - type: tube
      name: tube
      center_xy_m: [0.0, 0.0]
      inner_radius_m: 0.6
      outer_radius_m: 0.8
      z_min_m: 0.6
      z_max_m: 1.0
