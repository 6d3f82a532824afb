# An orientation gate that gates nothing
# expect: estimator.max_rotation_rate_dps: must be in (0, 5000]
estimator:
  max_rotation_rate_dps: 1.0e300
