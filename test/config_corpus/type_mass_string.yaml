# Mass as text
# expect: vehicle.mass_kg: must be a number
vehicle:
  mass_kg: heavy
