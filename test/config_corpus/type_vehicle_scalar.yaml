# A section that is not a map
# expect: vehicle: must be a map
vehicle: 5
