# A coast that starts after the estimator has already restarted
# expect: estimator.coast_after_s: must be <= max_gap_s
estimator:
  coast_after_s: 1.5
