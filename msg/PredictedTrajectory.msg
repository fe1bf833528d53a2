# Predicted flight from a filtered state: the arc, the first bounce and the hitting point.
# header.stamp: stamp of the observation (or state) the prediction starts from;
# header.frame_id: frame of every position ("table").
Header header
int32 trajectory_id
# The state the prediction starts from.
BallState start
# Arc samples: positions [m] at absolute times `times` (parallel arrays).
geometry_msgs/Point[] positions
time[] times
# First bounce: incident state at contact; `bounce_on_table` false when it lands off the table.
bool has_bounce
bool bounce_on_table
BallState bounce
# Row-major 3x3 covariance of the bounce position [m^2]; σ of the bounce time [s].
float64[9] bounce_covariance
float64 bounce_time_sigma
# Hitting point: state where the ball crosses the hitting plane.
bool has_hit
BallState hit
# Row-major 3x3 covariance of the hit position [m^2]; σ of the hit time [s].
float64[9] hit_covariance
float64 hit_time_sigma
# Hitting plane: x = plane_value (PLANE_X) or z = plane_value while descending (PLANE_Z) [m].
uint8 PLANE_X = 0
uint8 PLANE_Z = 1
uint8 plane_axis
float64 plane_value
# Wall-clock time spent computing this prediction [s].
float64 compute_time
