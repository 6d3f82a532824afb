# Qp_weight with condition number 1e4
# expect: rectifier.qp_weight: every entry must be in [1e-3, 1e3] and max/min <= 1e3
rectifier:
  qp_weight: [100.0, 0.01, 1.0]
