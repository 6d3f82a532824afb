# Crazyflie 2.x with mocap markers, as flown in the paper. Physical and safety values: no
# defaults in the code, every one of them must be here.
vehicle:
  mass_kg: 0.033                 # with battery and four markers
  max_tilt_deg: 30.0             # largest roll and largest pitch the rectifier may command
  # The onboard loops, for barrier_model: braking (modelled as pure delays of the acceleration).
  attitude_time_constant_s: 0.15 # attitude step to 63 % (firmware PID in attitude mode)
  motor_time_constant_s: 0.03    # thrust step to 63 %
  thrust_map:                    # eq. (13): F_i = c2 PWM^2 + c1 PWM + c0 per rotor [N]
    c2_n_per_pwm2: 2.130295e-11
    c1_n_per_pwm: 1.032633e-6
    c0_n: 5.484560e-4
    num_rotors: 4
    pwm_min: 0.0                 # crazyflie_ros cmd_vel range
    pwm_max: 60000.0
