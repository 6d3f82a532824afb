# A NaN box corner
# expect: scenario.constraints[0].min_m: required, a list of 3 finite numbers
scenario:
  constraints:
    - {type: box, name: box, min_m: [.nan, -1, 0.6], max_m: [1, 1, 1]}
