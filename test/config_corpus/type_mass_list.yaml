# Mass as a list
# expect: vehicle.mass_kg: must be a number
vehicle:
  mass_kg: [0.033]
