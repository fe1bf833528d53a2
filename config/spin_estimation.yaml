# topspin/SpinEstimation (brand mode, 001 sections III-IV). Defaults; every key is checked
# against the code by test/ros/test_spin_estimation_params.cpp.
cameras: "pantilt_left,pantilt_right"  # pan-tilt camera namespaces: <name>/image_raw, <name>/camera_info
frame: "table"            # frame of the ball state (input) and the spin (output)
frame_tolerance: 0.002    # images this close in time are one frame [s]
state_timeout: 0.1        # a ball state older than this is not used [s]
prior_timeout: 0.5        # a trajectory spin (spin_prior) older than this is not used [s]
ball_radius: 0.02         # ball radius r [m]
threshold: 12.0           # smallest brand threshold T_r of 001 eq (5) [grey levels]
relative_threshold: 0.3   # T_r(x, y) as a share of the background I_bk(x, y) [-]
alpha: 0.5                # background update rate of 001 eq (6) at 120 fps [-]
min_confidence: 0.4       # brand readings below this confidence (cos of the view angle, 001) are dropped [-]
brand_angular_radius: 0.35  # half-angle of the ball's printed brand disc seen from its centre; a brand cut by the limb is located by fitting its rim to this size (0: no rim fit) [rad]
min_frames: 3             # brand frames before a spin is estimated [-]
max_rate: 700.0           # largest spin rate searched (aliases beyond are ignored) [rad/s]
prior_from_state: false   # also take the trajectory prior from the state's spin (state from a filter with spin as state)
setup: "ittf"             # the lab's table and net: ittf, no_net or a setup YAML file; its surface tells when the ball bounced between its state and an image (the brand track restarts there)
tf_queue: 3               # images per camera held (tf2 MessageFilter) until the camera's tf at their stamp arrives (moving pan-tilt heads); the oldest is dropped, seen without a brand, when more wait [-]
max_future_s: 0.5         # a stamp further ahead of this node's clock (sim-time aware) is dropped [s]
order_reset_s: 2.0        # a stamp jumping further than this from the last, or the clock going back, restarts the order check (new flight, replay) [s]
max_lag_s: 0.5            # warn (and count in diagnostics) when a stamp is further behind the clock [s]
