# One 3-D measurement of the ball centre (triangulated by the stereo system, or simulated).
# header.stamp: exposure time of the frames the position comes from.
# header.frame_id: frame of `position` and `position_covariance` (normally "table").
Header header
# Ball centre [m] in header.frame_id.
geometry_msgs/Point position
# Row-major 3x3 covariance of `position` [m^2]; must be symmetric positive definite.
float64[9] position_covariance
# Sub-pixel image centre of the ball per camera [px] (u right, v down, REP-103 optical).
# Empty when not known (e.g. simulated without rendering). Parallel arrays.
float64[] pixel_u
float64[] pixel_v
# Optical frame id of each camera in pixel_u/pixel_v.
string[] camera_frames
# Producer of the measurement: "stereo", "sim", "bag", ...
string source
