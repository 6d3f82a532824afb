# Mass deleted (a stale parameter must not fill it in)
# expect: vehicle.mass_kg: required (a number), missing
vehicle:
  mass_kg: ~
