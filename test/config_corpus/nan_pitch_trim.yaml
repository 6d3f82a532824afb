# A pitch trim that is not a number
# expect: node.pitch_trim_deg: must be a finite number
node:
  pitch_trim_deg: .nan
