# An invalid ROS name for the emergency service (aborted the node when B was pressed)
# expect: node.emergency_service: must be
node:
  emergency_service: "bad name!"
