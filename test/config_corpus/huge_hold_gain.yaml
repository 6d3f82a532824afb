# Height-hold gain 1e300
# expect: supervisor.hold_kp_per_s2: must be in (0, 100]
supervisor:
  hold_kp_per_s2: 1.0e300
