# Scenario 2 of the paper: a virtual tube (annulus) about the z axis, eq. (17), with the box's
# z bounds.
# Every coordinate, size and offset within +-100 m (a flight room); speed limits (0, 20] m/s,
# rates and poles (0, 0.2 * node.rate_hz] 1/s; the supervisor's landed_height_m below the
# lowest floor.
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
    # The radial barriers do not limit the speed along the tube: a pilot can accelerate until
    # the centripetal demand v^2/R exceeds what 30 deg of tilt gives (5.7 m/s^2), and then
    # nothing can keep the vehicle inside (DESIGN.md). With the attitude loop's lag, a
    # commanded centripetal acceleration arrives rotated and pushes along the tube; at 0.5 m/s
    # that error stays small (measured: <= 2 cm outside the 0.2 m wide tube, see README).
    - type: speed_limit
      name: speed_limit
      max_horizontal_speed_mps: 0.5
      rate_per_s: 2.0
