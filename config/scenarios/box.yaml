# Scenario 1 of the paper: teleoperated flight inside a virtual box, eq. (14)-(16).
scenario:
  name: box
  constraints:
    - type: box
      name: box
      min_m: [-1.0, -1.0, 0.6]
      max_m: [1.0, 1.0, 1.0]
