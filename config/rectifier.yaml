# How the rectifier works (not the vehicle, not the scenario).
rectifier:
  # braking: the braking curve v_max(h) = sqrt(2 a_b h + v0^2) - v0 as a first-order CBF, on the
  # state predicted over the delays (radio + the vehicle's time constants) with the commands in
  # flight and on the state now, a_b a fraction of what the tilt and thrust limits give, a
  # disturbance observer, and a speed limit for the tube derived from its radius
  # (doc/safety.md). paper_ecbf: eq. (10) as in the paper (with the poles and the lag below).
  # robust_braking (experimental): the braking curve on the measured attitude, see below.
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
  # robust_braking (besides the braking section): the state is predicted from the measured
  # attitude through the vehicle's dead time and lag, at the slowest timing below; a thrust scale
  # and a horizontal bias are learned from the measured attitude; a margin near the zero set
  # covers what the model still gets wrong (doc/error_budget.md). Experimental, not the default.
  robust_braking:
    time_constant_uncertainty: 0.3   # predict with the lags this much slower than identified
    latency_uncertainty_s: 0.01      # ... and the dead time this much longer
    horizontal_margin_mps2: 0.3      # acceleration error the rows tolerate near a wall
    vertical_margin_mps2: 0.5        # ... near the floor and ceiling
    margin_band_m: 0.2               # whole within this of the zero set, none beyond twice it
    max_yaw_rate_near_walls_dps: 60.0  # yaw-rate cap within yaw_cap_distance_m of a wall
    yaw_cap_distance_m: 0.3
    thrust_scale_time_constant_s: 0.5  # the thrust per weight learned in flight
    thrust_scale_range: 0.4          # kept within 1 +- this; limits count on it as it converges
    touchdown_speed_mps: 0.15        # fastest descent onto the ground it took off from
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
  # Diagonal weight of |u_hat - u|^2 (eq. (11)), the QP's Hessian: each entry in [1e-3, 1e3] and
  # max/min <= 1e3 (its condition number).
  qp_weight: [1.0, 1.0, 1.0]
  # paper_ecbf: ECBF poles of eq. (10), by barrier direction: horizontal barriers slow relative to the
  # attitude lag, floor and ceiling fast (DESIGN.md). A scenario file may override them.
  # Each pole > 0 and <= 0.2 * node.rate_hz (20 /s at 100 Hz): the barrier condition holds only
  # at the control steps.
  poles:
    horizontal_per_s: [1.5, 1.5]
    vertical_per_s: [8.0, 8.0]

estimator:
  position_noise_m: 0.001        # mocap noise, (0, 0.1]
  acceleration_noise_mps2: 1.0   # white-acceleration process noise of the velocity filter, x
                                 # and y (lower: smoother velocity, fewer needless overrides),
                                 # (0, 100]
  vertical_acceleration_noise_mps2: 3.0  # z: thrust steps are not modelled; a slower filter
                                 # lets the floor and ceiling barriers overshoot; (0, 100]
  tilt_acceleration: true        # predict with the acceleration the measured tilt gives in
                                 # level flight (without it the velocity lags in every turn)
  max_speed_mps: 6.0             # a pose implying faster motion is a mocap glitch, (0, 20]
  jump_margin_m: 0.05            # [0, 1]
  max_rotation_rate_dps: 1000.0  # a pose turned faster than this (plus the margin) since the
  rotation_jump_margin_deg: 10.0 # last one is a mocap glitch (yaw flipped, body upside down)
  max_gap_s: 1.0                 # a longer gap restarts the filter (velocity unknown), (0, 1]
  # Gaps in the poses: beyond coast_after_s the estimate coasts on the model (the commands sent,
  # the learned disturbance), every barrier gets a margin of 1/2 e t^2 (e below, t the coast's
  # age), and the pilot's tilt is capped (supervisor.coast_max_tilt_deg) until
  # supervisor.pose_timeout_s, when the pose-lost landing begins.
  coast_after_s: 0.1             # (0, max_gap_s]
  coast_acceleration_error_mps2: 1.0  # how wrong the model may be while coasting, [0, 20]
  max_stamp_lead_s: 0.15         # a pose stamped further ahead of the node's clock is rejected
                                 # (a wrong mocap clock); [0, 0.5], below max_gap_s. Lock-step
                                 # simulated time lags the poses by up to ~0.1 s when loaded
  latency_compensation_s: 0.01   # predict the state this far ahead (mocap latency)

supervisor:
  pose_timeout_s: 0.5            # no pose this long: the pose-lost landing; <= estimator.max_gap_s
  coast_max_tilt_deg: 10.0       # the pilot's roll and pitch while coasting through a gap
  joy_timeout_s: 0.5             # needs the joy driver's autorepeat_rate >= 20 Hz
  # Pose lost (and rectifier failed): land on the estimate, coasting on the model without
  # poses: brake to rest, level against the learned disturbance, its hover thrust, descend at
  # descent_speed_mps; motors off on the ground (measured), or touchdown_wait_s after the
  # model's height fell below landed_height_m.
  landing_speed_mps: 0.2         # the descent starts at this speed, (0, 1]
  landing_speed_ramp_mps2: 0.05  # and grows this fast (brings down a vehicle the model thinks
                                 # is sinking faster than it is), [0, 1]
  landing_max_speed_mps: 0.4     # up to this, [landing_speed_mps, 1]
  landing_velocity_gain_per_s: 4.0  # (0, 20]
  landing_max_tilt_deg: 20.0     # braking tilt, (0, 45]
  touchdown_wait_s: 3.0          # [0, 10]
  learning_time_constant_s: 4.0  # the hover thrust and trim flown without poses: the
                                 # rectifier's disturbance observer averaged this long, [0, 30]
  # Link lost (and a landing with no state at all): level, open-loop thrust below hover, then
  # motors off.
  descent_thrust_fraction: 0.93  # of the hover thrust m g: sinks at 0.7 m/s^2
  descent_duration_s: 2.5
  # Joystick lost: hold the height, then land on the mocap height, then disarm.
  joy_lost_hold_s: 2.0
  descent_speed_mps: 0.3
  landed_height_m: 0.08          # (0, 2] and below the scenario's lowest floor
  descent_timeout_s: 10.0
  hold_kp_per_s2: 4.0            # (0, 100]
  hold_kd_per_s: 3.0             # (0, 20]
  hold_max_accel_mps2: 3.0
  rectifier_failure_timeout_s: 0.2
  # node.link_topic silent this long = no link (crazyflie_server's rssi comes with every radio
  # ack, hundreds per second while linked)
  link_timeout_s: 0.5
  # After arming, until it first reaches hover, the pilot's thrust may rise this fast at most:
  # hover (~41800) 0.35 s after arming; in [1000, 1e6]
  arm_thrust_slew_pwm_per_s: 120000.0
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
  trigger: pose                  # pose: step on every pose, the timer a heartbeat | timer
  pose_source: topic             # topic | tf
  world_frame: world
  vehicle_frame: crazyflie
  marker_rate_hz: 20.0
  emergency_service: emergency
  emergency_timeout_s: 1.0       # the call runs beside the loop; no answer by then is an ERROR
  # The link to the vehicle is needed to arm, and its loss is a failsafe: cmd_vel_subscriber
  # (crazyflie_server subscribes when it adds the vehicle), plus link_topic if set (a topic the
  # driver publishes only while linked: crazyflie_ros' rssi with enable_logging). none: no check.
  link_check: cmd_vel_subscriber
  link_topic: ""
  # A crazyflie_driver/UpdateParams service the driver answers only once it forwards cmd_vel
  # (crazyflie_server: update_params; it subscribes to cmd_vel and publishes rssi while it is
  # still connecting), called with an empty list; the link counts only once it has answered.
  link_ready_service: ""
  shutdown_zero_s: 0.5           # SIGINT / SIGTERM / rosnode kill: zero thrust this long, then exit
  # Trims [deg] added to cmd_vel's roll (linear.y) and pitch (linear.x) while thrust > 0, as
  # crazyflie_add's roll_trim / pitch_trim would be (teleop.launch keeps those at 0: the driver
  # would add them after the rectifier, which would not know). identify_vehicle measures the
  # angle the vehicle holds at zero command.
  roll_trim_deg: 0.0
  pitch_trim_deg: 0.0
