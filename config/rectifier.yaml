# How the rectifier works (not the vehicle, not the scenario).
rectifier:
  # exact: the thrust direction of eq. (3); small_angle: the paper's eq. (6)/(7) as written.
  attitude_model: exact
  # Take the thrust magnitude from the measured tilt, F = m (u_z + g) / cos(tilt): removes the
  # sinking of eq. (6) at large tilt and the ceiling overshoot of the exact map (DESIGN.md).
  thrust_from_measured_tilt: true
  max_compensated_tilt_deg: 40.0
  # Judge the barriers where the vehicle will be once the onboard attitude loop has realised
  # the last command (about 0.1-0.15 s on a Crazyflie): the lag, not the double integrator, is
  # what breaks eq. (10) on a real vehicle. 0 = the paper's instantaneous model.
  attitude_lag_compensation_s: 0.1
  qp_weight: [1.0, 1.0, 1.0]     # diagonal weight of |u_hat - u|^2 (eq. (11))
  # ECBF poles of eq. (10), by barrier direction: horizontal barriers slow relative to the
  # attitude lag, floor and ceiling fast (DESIGN.md). A scenario file may override them.
  poles:
    horizontal_per_s: [1.5, 1.5]
    vertical_per_s: [8.0, 8.0]

estimator:
  position_noise_m: 0.001        # mocap noise
  acceleration_noise_mps2: 1.0   # white-acceleration process noise of the velocity filter, x
                                 # and y (lower: smoother velocity, fewer needless overrides)
  vertical_acceleration_noise_mps2: 3.0  # z: thrust steps are not modelled; a slower filter
                                 # lets the floor and ceiling barriers overshoot
  tilt_acceleration: true        # predict with the acceleration the measured tilt gives in
                                 # level flight (without it the velocity lags in every turn)
  max_speed_mps: 6.0             # a pose implying faster motion is a mocap glitch
  jump_margin_m: 0.05
  max_gap_s: 0.2                 # a longer gap restarts the filter
  max_stamp_lead_s: 0.15         # a pose stamped further ahead of the node's clock is rejected
                                 # (a wrong mocap clock); below max_gap_s. Lock-step simulated
                                 # time lags the poses by up to ~0.1 s on a loaded machine
  latency_compensation_s: 0.01   # predict the state this far ahead (mocap latency)

supervisor:
  pose_timeout_s: 0.1            # 10 frames of 100 Hz mocap
  joy_timeout_s: 0.5             # needs the joy driver's autorepeat_rate >= 20 Hz
  # Pose lost: level, open-loop thrust below hover, then motors off (a last resort: no state).
  descent_thrust_fraction: 0.93  # of the hover thrust m g: sinks at 0.7 m/s^2
  descent_duration_s: 2.5
  # Joystick lost: hold the height, then land on the mocap height, then disarm.
  joy_lost_hold_s: 2.0
  descent_speed_mps: 0.3
  landed_height_m: 0.08
  descent_timeout_s: 10.0
  hold_kp_per_s2: 4.0
  hold_kd_per_s: 3.0
  hold_max_accel_mps2: 3.0
  rectifier_failure_timeout_s: 0.2
  yaw_hold:                      # the paper's yaw PID: holds yaw at the setpoint
    kp_per_s: 3.0
    ki_per_s2: 0.5
    kd: 0.0
    max_yaw_rate_dps: 90.0
    max_integral_dps: 30.0
    stick_threshold_dps: 5.0
    max_dt_s: 0.1
    setpoint_deg: 0.0

node:
  rate_hz: 100.0
  trigger: timer                 # timer | pose
  pose_source: topic             # topic | tf
  world_frame: world
  vehicle_frame: crazyflie
  marker_rate_hz: 20.0
  emergency_service: emergency
