# An unknown model
# expect: rectifier.attitude_model: must be exact or small_angle
rectifier:
  attitude_model: fancy
