# Crazyflie 2.x with mocap markers, as flown in the paper. Physical and safety values: no
# defaults in the code, every one of them must be here.
vehicle:
  mass_kg: 0.033                 # with battery and four markers
  max_tilt_deg: 30.0             # largest roll and largest pitch the rectifier may command
  # The onboard loops (identify_vehicle measures them). braking models each as a pure delay of
  # the acceleration; robust_braking as a dead time and a first-order lag.
  attitude_time_constant_s: 0.15 # attitude step to 63 % (firmware PID in attitude mode)
  attitude_dead_time_s: 0.015    # before the attitude starts to move (robust_braking)
  motor_time_constant_s: 0.03    # thrust step to 63 %
  yaw_rate_time_constant_s: 0.06 # yaw-rate step to 63 % (robust_braking)
  thrust_map:                    # eq. (13): F_i = c2 PWM^2 + c1 PWM + c0 per rotor [N]
    c2_n_per_pwm2: 2.130295e-11
    c1_n_per_pwm: 1.032633e-6
    c0_n: 5.484560e-4
    num_rotors: 4
    pwm_min: 0.0                 # crazyflie_ros cmd_vel range
    pwm_max: 60000.0
