# One scalar barrier of the rectifier's constraint set at one tick.
string name          # e.g. "box/x_max", "tube/outer", "obstacle"
float64 h            # barrier value h(x) [m] (>= 0 is safe)
float64 h_dot        # dh/dt [m/s]
float64 multiplier   # QP Lagrange multiplier of its row (0 when inactive)
bool engaged         # enforced: h >= 0 has been seen since arming
bool active          # its row is in the QP's active set (it is changing the pilot's input)
