# A boolean that is neither
# expect: rectifier.thrust_from_measured_tilt: must be true or false
rectifier:
  thrust_from_measured_tilt: maybe
