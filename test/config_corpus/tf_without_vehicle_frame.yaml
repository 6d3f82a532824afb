# Poses from tf without the vehicle frame to look up
# expect: node.vehicle_frame: must not be empty with pose_source: tf
node:
  pose_source: tf
  vehicle_frame: ""
