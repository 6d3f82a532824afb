# One number where a pair is needed
# expect: poles.horizontal_per_s: required, a list of 2 finite numbers
rectifier:
  poles:
    horizontal_per_s: 1.5
