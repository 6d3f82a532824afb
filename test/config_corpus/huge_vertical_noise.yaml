# Vertical acceleration noise 1e300
# expect: estimator.vertical_acceleration_noise_mps2: must be in (0, 100]
estimator:
  vertical_acceleration_noise_mps2: 1.0e300
