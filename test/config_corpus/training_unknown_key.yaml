# A typo in the training block
# expect: training.pilot: unknown key
training:
  pilot: ada
