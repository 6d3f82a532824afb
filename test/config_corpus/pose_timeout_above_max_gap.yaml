# The node would coast past the gap that restarts the estimator's velocity
# expect: supervisor.pose_timeout_s: must not exceed estimator.max_gap_s
estimator:
  max_gap_s: 0.3
