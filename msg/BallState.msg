# Filtered kinematic state of the ball (the EKF's output, or a state given to a service).
# header.stamp: time the state refers to; header.frame_id: frame of every vector ("table").
Header header
# Ball centre [m].
geometry_msgs/Point position
# Centre velocity [m/s].
geometry_msgs/Vector3 velocity
# Angular velocity ω [rad/s] (zero with spin_valid = false when unknown).
geometry_msgs/Vector3 spin
bool spin_valid
# Row-major 9x9 covariance over [p (m), v (m/s), ω (rad/s)] in SI units squared.
float64[81] covariance
# Flight phase.
uint8 PHASE_UNKNOWN = 0
uint8 PHASE_INCOMING = 1      # flying, before the first bounce of this flight
uint8 PHASE_AFTER_BOUNCE = 2  # flying, after at least one bounce
uint8 phase
# Flight id (increments when the filter restarts on a new ball); bounces seen in this flight.
int32 trajectory_id
int32 bounces
# Normalised innovation squared of the last accepted observation [-].
float64 nis
