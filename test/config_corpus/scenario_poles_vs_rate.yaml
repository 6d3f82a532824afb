# A scenario's pole override too fast for 100 Hz
# expect: scenario.poles.horizontal_per_s: both poles must be <= 20
scenario:
  poles:
    horizontal_per_s: [30.0, 30.0]
    vertical_per_s: [8.0, 8.0]
