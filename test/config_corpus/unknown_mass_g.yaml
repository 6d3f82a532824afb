# Mass in grams under a typo'd key
# expect: vehicle.mass_g: unknown key
vehicle:
  mass_g: 33
