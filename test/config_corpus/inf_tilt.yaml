# Infinite tilt
# expect: vehicle.max_tilt_deg: must be a finite number
vehicle:
  max_tilt_deg: .inf
