# Box corners +-1e308 (constrains nothing; max - min overflows)
# expect: scenario.box.min_m: must be finite and within +-100 m
scenario:
  constraints:
    - {type: box, name: box, min_m: [-1.0e308, -1.0e308, -1.0e308], max_m: [1.0e308, 1.0e308, 1.0e308]}
