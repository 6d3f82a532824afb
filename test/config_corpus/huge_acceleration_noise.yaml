# Acceleration noise 1e300 (never armable)
# expect: estimator.acceleration_noise_mps2: must be in (0, 100]
estimator:
  acceleration_noise_mps2: 1.0e300
