# topspin/TrajectoryPrediction: EKF + predictor (docs/design/contracts.md section 4). Every
# parameter with its default (test/ros/test_config_defaults.cpp checks these against the code and
# cfg/Prediction.cfg).
model: topspin                # flight and rebound model: preset name or YAML file
setup: ittf                   # the lab's table and net: ittf | no_net | YAML file (docs/design/contracts.md section 12)
net_sigma_floor: 0.005        # measurement sigma floor at the net plane: the arc stops at the net only > 3 sigma into it [m]
frame: table                  # frame the filter runs in; observations in another frame are dropped
accel_noise: 0.5              # EKF white acceleration noise density q [m/s^2/sqrt(Hz)] (live)
spin_noise: 5.0               # EKF spin random walk [rad/s/sqrt(s)] (live)
gate_chi2: 16.27              # Mahalanobis gate on the innovation, chi-square 3 dof [-] (live)
spin_as_state: true           # estimate spin in the state (spin from the trajectory); false = input
spin_input_prior: true        # spin_as_state false: true = the spin input is the prior of the state's spin, updated by the observations (an uncertain spin moves the prediction by its covariance; after a bounce, a spin stamped after it is a measurement of the spin at the bounce and re-filters only the flight after it); false = a fixed input
init_velocity_sigma: 5.0      # prior sigma of the velocity at initialisation [m/s]
init_spin_sigma: 300.0        # prior sigma of the spin at initialisation [rad/s]
max_gap: 0.1                  # restart the track after this long without data [s]
max_consecutive_rejections: 5 # restart after this many gated observations in a row [-]
hit_plane_axis: x             # hitting plane: x (x = value, crossed toward the robot) | z (height) (live)
hit_plane_value: -1.37        # hitting plane coordinate [m] (live)
horizon: 1.5                  # longest prediction [s] (live)
arc_dt: 0.01                  # spacing of the published arc samples [s]
integration_dt: 0.005         # RK4 step of the prediction [s]
min_track_length: 5           # observations in a flight before predicting [-]
output_queue: 100             # outgoing queue of state and prediction per subscriber: a subscriber further behind loses the oldest [messages]
spin_timeout: 0.3             # a /topspin/spin message older than this is not used [s]
silent_timeout: 1.0           # warn (throttled) when no observation arrives for this long [s]
use_rebound_parameters: true  # apply the latched /topspin/rebound/parameters to the model
bounce_hypotheses: true       # gated observations near a bounce: re-run from before it with the contact at candidate times, keep one that passes the gate (instead of a restart)
hypothesis_velocity_sigma: 1.0 # rebound-model error added to the velocity under a bounce hypothesis [m/s]
max_future_s: 0.5         # a stamp further ahead of this node's clock (sim-time aware) is dropped [s]
order_reset_s: 2.0        # a stamp jumping further than this from the last, or the clock going back, restarts the order check (new flight, replay) [s]
max_lag_s: 0.5            # warn (and count in diagnostics) when a stamp is further behind the clock [s]
max_input_lag_s: 0.1       # no prediction is published from an observation that arrived later than the stream's usual lag (smallest over 10 s; sim-time aware) by more than this: the backlog after a link outage is filtered, its predictions held back, counted in diagnostics [s]
