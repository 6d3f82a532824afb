# Scenario 3 of the paper: a physical obstacle, eq. (19)/(20), inside the box of scenario 1
# (the paper adds the box "in case a novice user causes the quadrotor to fly too far").
#
# Interpretation (the paper gives a = 1, b = 2, c = 4 without units or a centre): a, b, c are
# the obstacle's half extents in decimetres, so the obstacle is a real 0.2 x 0.4 x 0.8 m box
# standing on the floor at the centre of the flight box; the super-ellipsoid with r = n = 4
# approximates it. d_s = 0.25 m is a true clearance: the barrier's zero set is the
# super-ellipsoid with half extents + d_s, so the vehicle keeps 0.25 m from every face, and its
# top (0.8 + 0.25 = 1.05 m) is above the ceiling: the pilot must fly around it, as in Fig. 7.
# Every coordinate, size and offset within +-100 m (a flight room); speed limits (0, 20] m/s,
# rates and poles (0, 0.2 * node.rate_hz] 1/s; the supervisor's landed_height_m below the
# lowest floor.
scenario:
  name: obstacle
  # Where the simulated vehicle stands on the floor before take-off [m], on the expert's loop
  # beside the obstacle: read by quadrotor_sim_node and the closed-loop tools (falsify,
  # envelope), left alone by the others.
  sim_start_m: [0.73, 0.0, 0.0]
  constraints:
    - type: super_ellipsoid
      name: obstacle
      center_m: [0.0, 0.0, 0.4]
      half_extents_m: [0.1, 0.2, 0.4]
      exponent_r: 4.0
      exponent_n: 4.0
      clearance_m: 0.25
    - type: box
      name: box
      min_m: [-1.0, -1.0, 0.6]
      max_m: [1.0, 1.0, 1.0]
