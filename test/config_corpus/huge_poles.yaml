# Poles 1e300
# expect: poles.horizontal_per_s: both poles must be <= 200
rectifier:
  poles:
    horizontal_per_s: [1.0e300, 1.0e300]
