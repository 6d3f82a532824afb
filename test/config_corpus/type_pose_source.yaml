# A pose source that is neither a topic nor tf
# expect: node.pose_source: must be topic or tf
node:
  pose_source: vrpn
