# One control cycle of topspin/PanTiltTracker (published on <head>/tracking).
Header header           # stamp: the cycle's time (image exposure, or joint state without an image)
string head             # the head's name (namespace)
uint8 MODE_SERVO = 0     # the ball seen: image-based servoing + feed-forward
uint8 MODE_POINTING = 1  # not in view: pointing at the predicted position
uint8 MODE_LOST = 2      # no image point and no prediction: holding (or pointing home)
uint8 mode
float64 error_px        # measured distance ball centre - image centre [px]; -1 when not seen
bool at_joint_limit     # a joint is at its limit (the ball may be out of reach)
float64[2] command      # joint velocity command sent (pan, tilt) [rad/s]
string message          # why, when not plain tracking
