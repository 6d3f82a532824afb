# A link check the node does not know
# expect: node.link_check: must be cmd_vel_subscriber or none
node:
  link_check: rssi
