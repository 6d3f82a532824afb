# Position noise 1e300 (never armable)
# expect: estimator.position_noise_m: must be in (0, 0.1]
estimator:
  position_noise_m: 1.0e300
