# Node rate 1e300
# expect: node.rate_hz: must be in [10, 1000]
node:
  rate_hz: 1.0e300
