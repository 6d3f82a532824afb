# Latency compensation 1e300
# expect: estimator.latency_compensation_s: must be in [0, 0.2]
estimator:
  latency_compensation_s: 1.0e300
