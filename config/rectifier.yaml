# How the rectifier works (not the vehicle, not the scenario).
rectifier:
  # exact: the thrust direction of eq. (3); small_angle: the paper's eq. (6)/(7) as written.
  attitude_model: exact
  # Take the thrust magnitude from the measured tilt, F = m (u_z + g) / cos(tilt): removes the
  # sinking of eq. (6) at large tilt and the ceiling overshoot of the exact map (DESIGN.md).
  thrust_from_measured_tilt: true
  max_compensated_tilt_deg: 40.0
  qp_weight: [1.0, 1.0, 1.0]     # diagonal weight of |u_hat - u|^2 (eq. (11))
  # ECBF poles of eq. (10), by barrier direction: horizontal barriers slow relative to the
  # attitude lag, floor and ceiling fast (DESIGN.md). A scenario file may override them.
  poles:
    horizontal_per_s: [1.5, 1.5]
    vertical_per_s: [8.0, 8.0]

estimator:
  position_noise_m: 0.001        # mocap noise
  acceleration_noise_mps2: 8.0   # white-acceleration process noise of the velocity filter
  max_speed_mps: 6.0             # a pose implying faster motion is a mocap glitch
  jump_margin_m: 0.05
  max_gap_s: 0.2                 # a longer gap restarts the filter
  latency_compensation_s: 0.01   # predict the state this far ahead (mocap latency)
