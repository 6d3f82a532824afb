# Not YAML at all (a whole file, not merged onto the good one)
# base: none
# expect: not valid YAML
vehicle: {mass_kg: [0.033
rectifier: ]]
