# Nobody's name
# expect: training.pilot_name: must not be empty
training:
  pilot_name: ""
