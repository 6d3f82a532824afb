# Vertical poles of 25 /s at 100 Hz
# expect: rectifier.poles.vertical_per_s: both poles must be <= 20
rectifier:
  poles:
    vertical_per_s: [25.0, 25.0]
