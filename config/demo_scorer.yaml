# topspin/DemoScorer: scores /topspin/prediction against /topspin/sim/truth (scripts/demo).
# Every parameter with its default (test/ros/test_config_defaults.cpp checks them).
bounce_lead: 0.1     # bounce-point error of the last prediction made this long before the true bounce [s]
hit_lead: 0.1        # hit-point error of the last prediction made this long before the true hit [s]
settle: 5.0          # after the simulator finished: write once a prediction past the last shot's scored instants (bounce/hit - lead) arrived, at most this long [s]
summary_json: ""     # where to write the summary JSON (contract keys); "" = do not write
summary_table: ""    # where to write the summary table; "" = do not write
