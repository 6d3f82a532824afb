# Max_speed_mps 1e300 (a 100 m mocap glitch would be fused)
# expect: estimator.max_speed_mps: must be in (0, 20]
estimator:
  max_speed_mps: 1.0e300
