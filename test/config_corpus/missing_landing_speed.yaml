# The pose-lost landing's speed deleted
# expect: supervisor.landing_speed_mps: required (a number), missing
supervisor:
  landing_speed_mps: ~
