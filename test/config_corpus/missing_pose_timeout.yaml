# A supervisor timeout deleted
# expect: supervisor.pose_timeout_s: required (a number), missing
supervisor:
  pose_timeout_s: ~
