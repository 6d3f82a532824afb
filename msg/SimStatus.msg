# The simulator's view of the vehicle that the rectifier cannot see.
Header header
bool thrust_locked        # firmware ignores commands until one with thrust 0 arrived
bool motors_running
bool crashed
string crash_reason       # "", "floor", "wall", "obstacle"
float64 crash_time_s
float64 crash_speed_mps
geometry_msgs/Point crash_position
