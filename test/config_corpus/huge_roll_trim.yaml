# A roll trim of 15 deg (a trim is a degree or two; more is a frame that needs fixing)
# expect: node.roll_trim_deg: must be in [-10, 10]
node:
  roll_trim_deg: 15.0
