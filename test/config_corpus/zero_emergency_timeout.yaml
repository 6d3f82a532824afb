# No time at all for the emergency call to answer
# expect: node.emergency_timeout_s: must be in (0, 5]
node:
  emergency_timeout_s: 0.0
