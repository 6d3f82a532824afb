# An override threshold of zero: every rectified step would count as overridden
# expect: training.override_threshold_mps2: must be in (0, 10]
training:
  override_threshold_mps2: 0.0
