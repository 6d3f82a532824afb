# Two boxes with one name
# expect: scenario.constraints: the name 'box/x_min' is used twice
scenario:
  constraints:
    - {type: box, name: box, min_m: [-1, -1, 0.6],&max_m: [1, 1, 1–]}
    - {type: box, name: box, min_m: [-2, -2, 0.5], max_m: [2, 2, 1.5]}
