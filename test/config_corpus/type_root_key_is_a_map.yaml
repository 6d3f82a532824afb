# A map as a key at the top
# expect: (root): every key must be a plain string
? {vehicle: 1}
: 2
