# topspin/BallSimulator: the embedded default scene (docs/design/contracts.md section 4). Every
# parameter with its default (test/ros/test_config_defaults.cpp checks these against the code).
model: topspin          # world model: preset (topspin|chen2010|zhang2014|nakashima2014) or YAML file
setup: ittf             # the world's table and net: ittf | no_net | YAML file
frame: table            # frame of the published observations and ground truth
shots: 0                # shots to fly; 0 = forever [-]
seed: 1                 # random seed of shots and measurement faults [-]
speed_min: 4.0          # launch speed range [m/s]
speed_max: 9.0          # [m/s]
spin_min: 0.0           # spin magnitude range [rad/s]
spin_max: 300.0         # [rad/s]
spin_axes: any          # spin axis: any (uniform) | topback (+-y) | none
serve_fraction: 0.0     # share of serves (bounce on the opponent's half first) [-]
rate_hz: 150.0          # camera rate [Hz]
noise_sigma: 0.002      # Gaussian position noise per axis [m]
drop_prob: 0.0          # probability a frame is lost [-]
outlier_prob: 0.0       # probability a frame is a gross outlier [-]
outlier_sigma: 0.15     # outlier displacement per axis [m]
tail_s: 0.05            # keep observing this long after the hitting plane [s]
gap_s: 0.4              # pause between shots (the filter restarts) [s]
start_delay: 1.0        # wait this long before the first shot (subscribers connect) [s]
wait_for_start: false   # true: fly nothing until a message on sim/start (std_msgs/Empty; latched works), start_delay unused
publish_spin: false     # also publish the true spin on `spin` (METHOD_GIVEN); false = spin from the trajectory
cameras_file: ""        # YAML of static camera frames (config/cameras.yaml) broadcast on tf2; "" = none
render_images: false    # image mode: render and publish the stereo pair (Image + CameraInfo) instead of the observation; drives /clock (needs /use_sim_time)
render_pantilt: false   # also simulate the pan-tilt heads: joint states, commands, tf, long-lens views (the heads: the shared pantilt/ namespace, config/pan_tilt_heads.yaml)
return_lead: 0.05        # return planning: execute the last racket command planned this long before the contact [s]
return_angle_sigma: 0.0  # execution noise on the racket face angles (0: exact) [rad]
return_speed_sigma: 0.0  # execution noise on the racket face velocity per axis (0: exact) [m/s]
