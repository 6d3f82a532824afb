# An example curriculum (scripts/training_data.py documents every key): the paper's three
# scenarios in order, each passed with three rounds in a row flown well inside, without a
# failsafe. Expertise is eq. (21) on the acceleration [(m/s^2)^2]: 0 for a pilot the rectifier
# never corrects.
#   scripts/training_report.py --db lab.sqlite --curriculum config/curriculum.yaml -o r.html
#   roslaunch cbf_teleop sim.launch pilot_name:=ada database:=$HOME/lab.sqlite \
#     curriculum:=$(rospack find cbf_teleop)/config/curriculum.yaml scenario:=next
curriculum:
  name: Crazyflie basics
  levels:
    - name: box
      scenario: box
      pass: {rounds_in_a_row: 3, max_expertise: 0.05, max_override_share: 0.05,
             max_excursion_m: 0.02, no_failsafe: true, min_duration_s: 30}
    - name: tube
      scenario: tube
      pass: {rounds_in_a_row: 3, max_expertise: 0.05, max_override_share: 0.05,
             max_excursion_m: 0.02, no_failsafe: true, min_duration_s: 30}
    - name: obstacle
      scenario: obstacle
      pass: {rounds_in_a_row: 3, max_expertise: 0.05, max_override_share: 0.05,
             max_excursion_m: 0.02, no_failsafe: true, min_duration_s: 30}
