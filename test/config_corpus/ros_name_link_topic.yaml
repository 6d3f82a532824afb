# A link topic ROS would refuse to subscribe to
# expect: node.link_topic: must be a valid ROS name or empty
node:
  link_topic: "rssi level"
