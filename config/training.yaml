# Pilot training (doc/training.md): the training log, how a round is scored, and the haptic cue.
# rectifier.launch loads this file and sets database, pilot_name, vehicle_name and
# rumble/enabled from its arguments (database:=, pilot_name:=, vehicle_name:=, rumble:=).
training:
  database: ""                   # the lab's training log, a SQLite file; "" = no log
  pilot_name: unknown            # who flies
  vehicle_name: crazyflie        # which vehicle; unique within a lab
  # override_threshold_mps2      # optional: a step counts as overridden when |u_hat - u| is
                                 # above this, (0, 10]; by default the threshold the flight
                                 # analysis counts overrides at (about 1 degree of tilt)
  airborne_above_arming_m: 0.05  # airborne: this far above the height at arming, (0, 1]
  entry_margin_m: 0.05           # a constraint's closest approach counts once the vehicle was
                                 # this far inside it (not the take-off through the floor)
  checkpoint_period_s: 1.0       # a running round is written this often, [0.1, 60]
  rumble:                        # gamepad rumble proportional to |u_hat - u| while overridden
    enabled: false
    full_scale_mps2: 4.0         # |u_hat - u| of full rumble, above override_threshold_mps2
    max_rate_hz: 10.0            # at most this many feedback messages a second, (0, 50]
    min_change: 0.05             # smallest change of intensity worth a message, [0, 0.5]
    refresh_s: 0.5               # a rumble is sent again this often while it lasts, (0, 5]
