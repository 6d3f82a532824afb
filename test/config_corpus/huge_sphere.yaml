# A keep-in sphere of radius 1e300
# expect: scenario.lamp.radius_m: must be > 0 and finite and within +-100 m
scenario:
  constraints:
    - {type: sphere, name: lamp, center_m: [0, 0, 1], radius_m: 1.0e300, keep_out: false}
