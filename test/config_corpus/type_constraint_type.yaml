# An unknown constraint type
# expect: scenario.constraints[0].type: must be one of
scenario:
  constraints:
    - {type: cone, name: cone}
