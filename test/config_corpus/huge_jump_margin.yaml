# A jump margin of 100 m
# expect: estimator.jump_margin_m: must be in [0, 1]
estimator:
  jump_margin_m: 100.0
