# More barriers than the QP has rows
# expect: scenario.constraints: they expand to
scenario:
  constraints:
    - {type: box, name: b0, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b1, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b2, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b3, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b4, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b5, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b6, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b7, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b8, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b9, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b10, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
    - {type: box, name: b11, min_m: [-1, -1, 0.6], max_m: [1, 1, 1]}
