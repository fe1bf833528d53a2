# The simulator's execution of one shot's racket command (topspin/BallSimulator, issue 21): the
# last RacketCommand planned at least ~return_lead before the TRUE contact at the hitting plane,
# applied to the true ball there (racket law, execution noise ~return_angle_sigma and
# ~return_speed_sigma), its return flown with the world model over the real table.
# header.stamp: the true contact time; header.frame_id: frame of `landing` ("table").
Header header
string shot_id
int32 shot_index
# A command planned in time was received; its header.stamp (the key the DemoScorer matches).
bool commanded
time command_stamp
# That command was feasible (only then executed).
bool feasible
# The executed return's first event was a bounce on the opponent's half; where (z = surface) [m].
bool landed
geometry_msgs/Point landing
