# Ground truth of one simulated shot (topspin/BallSimulator), published when the shot starts.
# header.stamp: launch time of the shot; header.frame_id: frame of every state ("table").
Header header
# Shot id ("shot-000", ...) and its index from 0.
string shot_id
int32 shot_index
# Launch state (position [m], velocity [m/s], spin [rad/s]).
BallState initial
# First bounce on the robot's half: incident state at contact (header.stamp = contact time).
bool has_bounce
BallState bounce
# Crossing of the simulator's hitting plane x = hit_plane_x [m].
bool has_hit
BallState hit
float64 hit_plane_x
# Time the shot's last observation is published [s since the epoch of header.stamp].
time end
