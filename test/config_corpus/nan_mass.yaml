# NaN mass
# expect: vehicle.mass_kg: must be a finite number
vehicle:
  mass_kg: .nan
