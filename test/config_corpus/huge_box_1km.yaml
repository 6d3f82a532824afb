# A box one kilometre wide
# expect: scenario.box.max_m: must be finite and within +-100 m
scenario:
  constraints:
    - {type: box, name: box, min_m: [-1, -1, 0.6], max_m: [1000, 1, 1]}
