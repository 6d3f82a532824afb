# The default vertical poles (8 /s) at 10 Hz
# expect: rectifier.poles.vertical_per_s: both poles must be <= 2 [1/s]
node:
  rate_hz: 10.0
