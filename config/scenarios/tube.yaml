# Scenario 2 of the paper: a virtual tube (annulus) about the z axis, eq. (17), with the box's
# z bounds.
# Every coordinate, size and offset within +-100 m (a flight room); speed limits (0, 20] m/s,
# rates and poles (0, 0.2 * node.rate_hz] 1/s; the supervisor's landed_height_m below the
# lowest floor.
scenario:
  name: tube
  # Where the simulated vehicle stands on the floor before take-off [m], on the mid-radius: read
  # by quadrotor_sim_node and the closed-loop tools (falsify, envelope), left alone by the others.
  sim_start_m: [0.7, 0.0, 0.0]
  constraints:
    - type: tube
      name: tube
      center_xy_m: [0.0, 0.0]
      inner_radius_m: 0.6
      outer_radius_m: 0.8
      z_min_m: 0.6
      z_max_m: 1.0
    # No hand-set speed limit: with barrier_model: braking the rectifier derives one from the
    # outer radius, min(sqrt((g tan(max tilt) - a_b) R), 0.1 R / D) = min(1.35, 0.53) = 0.53 m/s
    # for R = 0.8 m, a_b = 3.4 m/s^2 and the delay D = 0.15 s (doc/safety.md).
    # paper_ecbf needs one: add
    #   - {type: speed_limit, name: speed_limit, max_horizontal_speed_mps: 0.5, rate_per_s: 2.0}
