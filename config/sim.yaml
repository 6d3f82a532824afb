# quadrotor_sim_node: the Crazyflie 2.x model of crazyflie2SimParams() (mass, inertia, arm,
# eq. (13), motor lag, firmware-like attitude loop and command rules), and what is set here.
sim:
  seed: 1
  physics_rate_hz: 500.0         # how often the node advances the model (it integrates at 1 kHz)
  mocap_rate_hz: 100.0
  mocap_latency_s: 0.01          # a pose sampled at t is published at t + latency
  mocap_position_noise_m: 0.001
  mocap_orientation_noise_rad: 0.003
  mocap_stamp: delivery          # delivery (as vrpn_client_ros stamps) | sample (true capture time)
  wind_gust_std_n: 0.0           # 0 = no wind; e.g. 0.02 N of gusts
  wind_correlation_time_s: 1.0
  world_frame: world
  vehicle_frame: crazyflie
  start_yaw_deg: 0.0             # heading on the floor before take-off (the start point is the
                                 # scenario's sim_start_m)
  duration_s: 0.0                # > 0: print the flight summary and stop after this long
  summary_file: ""               # also write the summary there
  lockstep: false                # true: own /clock (with /use_sim_time) and wait for the
                                 # rectifier to fuse each pose: as fast as the loop answers,
                                 # the same on a loaded machine (sim.launch lockstep:=true)
  lockstep_timeout_s: 2.0        # wall time to wait for the rectifier before advancing anyway
