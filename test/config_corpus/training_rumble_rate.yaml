# A rumble rate that would flood the gamepad driver with ioctls
# expect: training.rumble.max_rate_hz: must be in (0, 50]
training:
  rumble:
    max_rate_hz: 1000.0
