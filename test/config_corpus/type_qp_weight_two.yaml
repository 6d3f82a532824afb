# Two weights for three axes
# expect: rectifier.qp_weight: required, a list of 3 finite numbers
rectifier:
  qp_weight: [1.0, 1.0]
