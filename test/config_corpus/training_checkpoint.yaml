# A checkpoint every hour: a killed node would lose the whole round
# expect: training.checkpoint_period_s: must be in [0.1, 60]
training:
  checkpoint_period_s: 3600
