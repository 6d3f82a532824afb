# A list item that is not a map
# expect: scenario.constraints[0]: must be a map
scenario:
  constraints: [box]
