# Scenario 1 of the paper: teleoperated flight inside a virtual box, eq. (14)-(16).
# Every coordinate, size and offset within +-100 m (a flight room); speed limits (0, 20] m/s,
# rates and poles (0, 0.2 * node.rate_hz] 1/s; the supervisor's landed_height_m below the
# lowest floor.
scenario:
  name: box
  # Where the simulated vehicle stands on the floor before take-off [m]: read by
  # quadrotor_sim_node and the closed-loop tools (falsify, envelope), left alone by the others.
  sim_start_m: [0.0, 0.0, 0.0]
  constraints:
    - type: box
      name: box
      min_m: [-1.0, -1.0, 0.6]
      max_m: [1.0, 1.0, 1.0]
