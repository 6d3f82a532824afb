# A fractional rotor count
# expect: vehicle.thrust_map.num_rotors: must be an integer
vehicle:
  thrust_map:
    num_rotors: 4.5
