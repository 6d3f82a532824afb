# Moving markers at 1 kHz (rviz would be flooded; the loop shares their thread)
# expect: node.marker_rate_hz: must be in [1, 60]
node:
  marker_rate_hz: 1000.0
