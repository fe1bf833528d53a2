# The pan-tilt heads (001 section III): loaded once into the `pantilt` namespace next to the
# nodelets (launch/pantilt.launch: /topspin/pantilt) and read there by topspin/BallSimulator's
# simulated heads (~render_pantilt; its private ~pantilt/ may override the simulation keys only)
# and by every topspin/PanTiltTracker (~heads_ns), through one reader (bridge::readHeadConfigs):
# the heads' names, base poses and limits cannot differ between the simulator and the trackers.
# A robot with real heads loads its own file with the same keys. Every key is checked against
# the code and the core (vision::defaultPanTiltLayout, vision::PanTiltLimits) by
# test/ros/test_pan_tilt_params.cpp.
heads: "pantilt_left,pantilt_right"  # head names: <name>/joint_states, <name>/command, <name>/image_raw, <name>/camera_info, frames <name>_base.._optical
# Limits of every head (a head's own section may override any of them) -- the one declaration,
# bridge::declareLimits:
pan_min: -2.6             # pan joint limits [rad]
pan_max: 2.6
tilt_min: -1.0            # tilt joint limits [rad] (positive looks down)
tilt_max: 1.2
velocity_max: 12.0        # joint velocity limit [rad/s]
acceleration_max: 300.0   # joint acceleration limit [rad/s^2]
latency: 0.008            # command to motion delay [s]
# Base poses, table frame (origin at the table centre, z up; the robot's end at x = -1.37 m).
# 001's layout: one head on each side of the table, set diagonally (neither line of sight along
# the common topspin y or sidespin z axes), facing the table centre (base_yaw = atan2(-y, -x)).
# Distance: a ball at speed v passing at distance d asks a head about v / d [rad/s] (the pan
# rate: v over the horizontal distance). The shots fly from x 1.4..2.4 m, |y| <= 0.6 m to the
# robot's end over |y| <= 0.76 m; 2.2 m to the side of the centre line keeps the ball at least
# 1.4 m (median 2.8 m) from the heads, and a 10 m/s ball then asks at most about 3.6 (left) and
# 5.5 (right, nearer the launch) rad/s, under half of velocity_max, leaving the other half to
# the feedback and the turn at the bounce (test_pan_tilt_layout measures it on simulated shots).
# The heads of the previous layout, 1.3 m from the centre on both axes, were asked 11-12 rad/s.
pantilt_left:
  base_x: -1.3            # [m]
  base_y: -2.2            # [m]
  base_z: 1.0             # [m] above the table surface
  base_yaw: 1.037         # zero-pan direction about z [rad]
pantilt_right:
  base_x: 1.3
  base_y: 2.2
  base_z: 1.0
  base_yaw: -2.105
# Simulation only (BallSimulator's heads; PanTiltHeadsParams):
every: 1                  # render the long-lens views every N-th simulator frame (only when the ball is in view) [-]
command_timeout: 0.05     # commands stamped longer ago than this are stale and ignored [s]
exposure: 0.0003          # long-lens shutter time [s]
noise_sigma: 2.0          # sensor noise [grey levels]
wait_commands: 0.05       # image mode: longest wall wait per frame for the trackers' commands [s]
occlusion_prob: 0.0       # probability a head's view of the ball is blocked (racket, hand): no image that frame [-]
trigger_offsets: "0.0,0.5"  # per head: hardware-trigger phase as a share of the frame period, in [0, 1); head 1 half a frame after head 0 (brand read at two interleaved phases: the 2 pi / T rate alias must fit both); its tf, joint state and image are stamped at its own exposure
trigger_jitter: "0.0,0.1"   # every head's frame i is delayed by a further entry (i mod 2) of the frame period: spacings 1.1 T and 0.9 T (peak 133 fps, mean 120 fps), so a rate alias must fit both and even one head alone pins the rate ("0.0": uniform frames)
