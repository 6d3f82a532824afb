# Qp_weight [1e300, 1e-300, 1] (an invalid QP at the first armed step)
# expect: rectifier.qp_weight: every entry must be in [1e-3, 1e3] and max/min <= 1e3
rectifier:
  qp_weight: [1.0e300, 1.0e-300, 1.0]
