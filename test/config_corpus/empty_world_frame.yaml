# An empty world frame
# expect: node.world_frame: must not be empty
node:
  world_frame: ""
