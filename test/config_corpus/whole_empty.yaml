# An empty file (a whole file, not merged onto the good one)
# base: none
# expect: vehicle: required (a map), missing
