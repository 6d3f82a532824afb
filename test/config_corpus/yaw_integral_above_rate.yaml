# Yaw integral limit above the yaw rate limit
# expect: supervisor.yaw_hold.max_integral_dps: must be in [0, 90 deg/s] (at most max_yaw_rate_dps)
supervisor:
  yaw_hold:
    max_integral_dps: 120.0
