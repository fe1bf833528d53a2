# The simulated pan-tilt heads of topspin/BallSimulator (~render_pantilt), loaded under
# ~pantilt/. Defaults; every key is checked against the code (bridge::PanTiltHeadsParams) and
# the core's vision::PanTiltLimits by test/ros/test_pan_tilt_params.cpp. The heads stand one on
# each side of the table (sim::BrandSceneConfig::defaultHeads()).
heads: "pantilt_left,pantilt_right"  # head names: <name>/joint_states, <name>/command, <name>/image_raw, <name>/camera_info, frames <name>_base.._optical
every: 1                  # render the long-lens views every N-th simulator frame (only when the ball is in view) [-]
pan_min: -2.6             # pan joint limits [rad]
pan_max: 2.6
tilt_min: -1.0            # tilt joint limits [rad] (positive looks down)
tilt_max: 1.2
velocity_max: 12.0        # joint velocity limit [rad/s]
acceleration_max: 300.0   # joint acceleration limit [rad/s^2]
latency: 0.008            # command to motion delay [s]
command_timeout: 0.05     # commands stamped longer ago than this are stale and ignored [s]
exposure: 0.0003          # long-lens shutter time [s]
noise_sigma: 2.0          # sensor noise [grey levels]
wait_commands: 0.05       # image mode: longest wall wait per frame for the trackers' commands [s]
occlusion_prob: 0.0       # probability a head's view of the ball is blocked (racket, hand): no image that frame [-]
trigger_offsets: "0.0,0.5"  # per head: hardware-trigger phase as a share of the frame period, in [0, 1); head 1 half a frame after head 0 (brand read at two interleaved phases: the 2 pi / T rate alias must fit both); its tf, joint state and image are stamped at its own exposure
