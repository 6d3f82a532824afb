# What the rectifier did at one control tick. header.stamp is the tick time.
Header header

uint8 MODE_DISARMED=0
uint8 MODE_ARMED=1
uint8 MODE_FAILSAFE=2
uint8 MODE_EMERGENCY=3
uint8 mode
string mode_name          # DISARMED, ARMED, FAILSAFE, EMERGENCY
string reason             # why the node is in this mode (failsafe cause, refused arming, ...)

# Inputs this tick used (for exact replay): header stamps of the newest joy and pose messages
# fused, and when that joy message was received (the joystick age is measured from then).
time joy_stamp
time joy_receive_stamp
time pose_stamp
float64 joy_age_s         # tick time - time the newest joy message was received
float64 pose_age_s        # tick time - stamp of the newest accepted pose

# Replay bookkeeping (rectifier_replay): this step's number and which input messages the node
# had consumed by its end, counted since the node started. *_seq is the header.seq that the
# publisher's ROS client gave the last of them; with the counts it identifies them in a bag.
uint32 tick                     # steps since the node started (the first step is 0)
uint32 poses_fused              # pose messages fused into the estimator (accepted or rejected)
uint32 pose_seq                 # header.seq of the last pose fused
uint32 joy_received             # joy messages received (valid or rejected)
uint32 joy_received_this_tick   # of those, received since the previous step
uint32 joy_seq                  # header.seq of the last joy message received
bool estimator_initialized      # two poses since the estimator (re)started

# State estimate the rectifier saw (world frame, ENU)
geometry_msgs/Point position      # [m]
geometry_msgs/Vector3 velocity    # [m/s]
float64 yaw_rad
float64 tilt_rad
float64 measured_roll_rad         # the latest pose's roll and pitch (eq. (1))
float64 measured_pitch_rad
float64 attitude_age_s            # how long before the tick they were measured [s]
# The state is the estimator's whenever it has a pose (all zero before the first). Beyond
# estimator/coast_after_s without a pose it coasts on the model (the commands sent, the learned
# disturbance below), and every position barrier is judged barrier_margin_m further inside.
bool coasting
float64 barrier_margin_m          # [m]

# Pilot command and rectified command (radians, PWM) and their collective thrust [N]
float64 pilot_roll_rad
float64 pilot_pitch_rad
float64 pilot_yaw_rate_radps
float64 pilot_thrust_pwm
float64 pilot_thrust_n
float64 roll_rad
float64 pitch_rad
float64 yaw_rate_radps
float64 thrust_pwm
float64 thrust_n

# Accelerations of eq. (8) and eq. (11) [m/s^2]
geometry_msgs/Vector3 u
geometry_msgs/Vector3 u_hat
bool overridden           # the command differs from the pilot's
bool tilt_clamped         # the rectified roll or pitch was clamped to vehicle/max_tilt_deg

# What the barriers assumed (rectifier/barrier_model): how far ahead they judged the state, the
# latencies that make it up and the disturbance observer's bias. The pose's age is pose_age_s;
# estimator/latency_compensation_s is added to it before the prediction.
string barrier_model              # braking | robust_braking | paper_ecbf
float64 mocap_latency_s           # estimator/latency_compensation_s
float64 radio_latency_s           # rectifier/radio_latency_s (braking)
float64 prediction_horizon_xy_s   # braking: radio latency + attitude time constant
float64 prediction_horizon_z_s    # braking: radio latency + motor time constant
geometry_msgs/Point predicted_position    # where the barriers were judged [m]
geometry_msgs/Vector3 disturbance         # observer bias d [m/s^2] (braking, robust_braking)
float64 thrust_scale              # thrust per weight over the vehicle file's (robust_braking; 1)
float64 mapped_yaw_rad            # the heading u_hat was mapped to roll and pitch with
bool yaw_rate_capped              # the pilot's yaw rate was capped near a wall (robust_braking)
float64 hover_thrust_pwm          # the PWM the model believes holds a level hover now
# What the coast and the pose-lost landing fly: d averaged over supervisor/learning_time_constant_s
# and shrunk by its spread [m/s^2]; its z is read as a thrust scale, x and y as a trim.
geometry_msgs/Vector3 learned_disturbance

ConstraintState[] constraints

# QP of eq. (11)
string qp_status          # optimal, relaxed, infeasible, iteration_limit, invalid_input
int32 qp_iterations
int32 qp_rows
float64 qp_relaxation     # uniform relaxation of the barrier rows when relaxed [m/s^2]
float64 qp_solve_time_s   # wall time of the step (estimate, supervisor, rectifier)

# Running expertise of eq. (21) since arming (smaller is better)
float64 expertise_roll_rad2
float64 expertise_pitch_rad2
float64 expertise_thrust_n2
float64 expertise_acceleration_m2ps4
float64 expertise_duration_s

# The link to the vehicle (FlightSupervisor policy (e)): what the node observed, and the verdict
bool link_checked           # node.link_check is not none
int32 link_cmd_subscribers  # subscribers of cmd_vel
bool link_message_required  # node.link_topic is set
float64 link_message_age_s  # since link_topic's last message [s] (inf: none yet)
string link_state           # present, not checked, or what is missing
# Readiness: why an arm press would be refused now (empty when ready or not DISARMED)
string not_ready
bool thrust_stick_seen_low  # seen at its bottom since the gamepad opened
bool thrust_slew_limited    # the pilot's thrust is capped by the post-arm slew
# The emergency service call (made beside the control loop): "", calling, answered, failed,
# no answer within emergency_timeout_s, no such service
string emergency_call
# Flight day: the driver's readiness, one source per input, the clock, the parameters
# (FlightSupervisor policies (e) and (h))
bool link_ready_required      # node.link_ready_service is set
bool link_ready               # it answered since cmd_vel gained its subscriber
string[] joy_publishers       # caller ids of joy's publishers heard within the last second
int32 joy_publishers_connected  # publishers connected to joy (silent ones too)
string[] pose_publishers      # the same for pose (empty with pose_source: tf)
int32 pose_publishers_connected
string joy_source             # the publisher the flight is bound to ("" while DISARMED)
string pose_source
string[] ignored_publishers   # heard on joy or pose while bound, not the bound ones: ignored
bool clock_stalled            # ROS time stands still while poses arrive (use_sim_time)
float64 clock_still_s         # how long ROS time has stood still [s, steady clock]
string[] changed_parameters   # keys that differ from what the launch loaded (arming refused)

# Pilot training (training.*): who flies, the round (an arming), the training log's state and
# the haptic cue
string pilot_name             # training.pilot_name ("" without a training log)
uint32 round                  # rounds begun since the node started (0: none yet)
bool round_running
string training_log           # off, starting, ok, database locked, disk full, error, queue full
int32 training_log_dropped    # round updates dropped because the writer fell behind
int32 training_log_errors     # failed opens and writes of the database (each retried)
float64 rumble_intensity      # the rumble last sent to the gamepad, [0, 1]
