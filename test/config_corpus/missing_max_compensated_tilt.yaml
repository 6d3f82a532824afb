# The tilt up to which thrust is raised for the measured tilt deleted: it changes the thrust
# commanded, so no default may stand in for it
# expect: rectifier.max_compensated_tilt_deg: required (a number), missing
rectifier:
  max_compensated_tilt_deg: ~
