# How the rectifier works (not the vehicle, not the scenario).
rectifier:
  # braking: the braking curve v_max(h) = sqrt(2 a_b h + v0^2) - v0 as a first-order CBF, on the
  # state predicted over the delays (radio + the vehicle's time constants) with the commands in
  # flight and on the state now, a_b a fraction of what the tilt and thrust limits give, a
  # disturbance observer, and a speed limit for the tube derived from its radius (README,
  # "Safety envelope"). paper_ecbf: eq. (10) as in the paper (with the poles and the lag below).
  barrier_model: braking
  radio_latency_s: 0.0           # cmd_vel -> vehicle; ~0.005-0.02 through crazyflie_server
  braking:
    horizontal_budget_fraction: 0.6  # a_b = 0.6 g tan(max tilt) = 3.4 m/s^2 at 30 deg
    vertical_budget_fraction: 0.4    # of the thrust range at the tilt limit (mass +-15 %)
    horizontal_wall_gain_per_s: 3.0  # slope of v_max at the wall: return speed per m outside
    horizontal_rate_per_s: 2.0       # alpha of d/dt(v_max - v_n) >= -alpha (v_max - v_n)
    vertical_wall_gain_per_s: 8.0
    vertical_rate_per_s: 8.0
    disturbance_time_constant_s: 1.0 # observer of mass / thrust-map / trim / wind errors; 0 = off
    max_disturbance_mps2: 2.0
  # exact: the thrust direction of eq. (3); small_angle: the paper's eq. (6)/(7) as written.
  attitude_model: exact
  # Take the thrust magnitude from the measured tilt, F = m (u_z + g) / cos(tilt): removes the
  # sinking of eq. (6) at large tilt and the ceiling overshoot of the exact map (DESIGN.md).
  thrust_from_measured_tilt: true
  max_compensated_tilt_deg: 40.0
  # paper_ecbf only: judge the barriers where the vehicle will be once the onboard attitude loop has realised
  # the last command (about 0.1-0.15 s on a Crazyflie): the lag, not the double integrator, is
  # what breaks eq. (10) on a real vehicle. 0 = the paper's instantaneous model.
  attitude_lag_compensation_s: 0.1
  qp_weight: [1.0, 1.0, 1.0]     # diagonal weight of |u_hat - u|^2 (eq. (11))
  # paper_ecbf: ECBF poles of eq. (10), by barrier direction: horizontal barriers slow relative to the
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
