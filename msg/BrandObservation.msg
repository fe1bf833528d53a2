# The ball's brand (logo) seen by one pan-tilt camera (001 section III-IV).
# header.stamp: exposure time; header.frame_id: optical frame of the camera that saw it.
Header header
# Unit vector from the ball centre to the brand centre [-], in `direction_frame`.
geometry_msgs/Vector3 direction
# Frame of `direction` (normally "table"; 001 eq (7)-(12) give it in the camera frame).
string direction_frame
# Brand centre in the image [px] (u right, v down).
float64 pixel_u
float64 pixel_v
# Ball centre in the image [px] and its apparent radius [px].
float64 ball_u
float64 ball_v
float64 ball_radius_px
# Detection confidence in [0, 1] [-] (fused by confidence across cameras).
float64 confidence
