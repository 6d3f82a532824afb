# A box with min above max
# expect: scenario.box.max_m: must be greater than min_m on every axis
scenario:
  constraints:
    - {type: box, name: box, min_m: [1, -1, 0.6], max_m: [-1, 1, 1]}
