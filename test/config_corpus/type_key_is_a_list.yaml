# A list as a key (found by fuzz_config: the loader threw)
# expect: vehicle: every key must be a plain string
vehicle:
  ? [mass_kg, max_tilt_deg]
  : [0.033, 30.0]
