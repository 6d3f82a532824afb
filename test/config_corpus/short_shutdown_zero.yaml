# Zero thrust on the way out for less than a radio round trip
# expect: node.shutdown_zero_s: must be in [0.1, 5]
node:
  shutdown_zero_s: 0.01
