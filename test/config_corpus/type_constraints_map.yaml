# Constraints as a map, not a list
# expect: scenario.constraints: required, a list
scenario:
  constraints: {type: box}
