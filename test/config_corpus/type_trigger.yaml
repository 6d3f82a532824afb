# An unknown trigger
# expect: node.trigger: must be timer or pose
node:
  trigger: sometimes
