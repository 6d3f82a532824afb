# A list instead of a map (a whole file, not merged onto the good one)
# base: none
# expect: vehicle: required (a map), missing
- vehicle
- rectifier
