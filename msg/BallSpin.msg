# The ball's angular velocity (spin), estimated from brand observations or from the trajectory.
# header.stamp: time the estimate refers to; header.frame_id: frame of `spin` (normally "table").
Header header
# Angular velocity ω [rad/s] in header.frame_id. Topspin for a ball flying toward -x is ω_y < 0.
geometry_msgs/Vector3 spin
# Row-major 3x3 covariance of `spin` [(rad/s)^2].
float64[9] spin_covariance
# How the estimate was made.
uint8 METHOD_BRAND = 0        # brand (logo) pose over frames (001 eq (17), RANSAC plane)
uint8 METHOD_TRAJECTORY = 1   # trajectory deviation (000 eq (32)-(33) or 002 Nelder-Mead)
uint8 METHOD_GIVEN = 2        # known in advance (simulation, calibration)
uint8 method
# Confidence in [0, 1] [-].
float64 confidence
# Flight this spin belongs to (BallState.trajectory_id); -1 when not known.
int32 trajectory_id
