# Full rumble below the override threshold: the pad would never rumble in proportion
# expect: training.rumble.full_scale_mps2: must be above training.override_threshold_mps2
training:
  override_threshold_mps2: 1.0
  rumble:
    full_scale_mps2: 0.5
