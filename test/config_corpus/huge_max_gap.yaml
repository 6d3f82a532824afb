# Max_gap_s 1e300
# expect: estimator.max_gap_s: must be in (0, 1]
estimator:
  max_gap_s: 1.0e300
