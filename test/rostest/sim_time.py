#!/usr/bin/python3
"""rostest node: /use_sim_time. The test drives /clock from t = 5000 s; the BallSimulator's
camera timer and stamps follow it, and the pipeline's states and predictions carry stamps in
the simulated clock (not the wall clock).

Counted, not timed (docs/design/testing.md): the clock starts once the pipeline's manager is
connected to it, and advances one camera frame at a time, each step once the simulator's time
reference of the previous frame is in (topspin_sync.FrameClock, lockstep); the stamps are read
once this node has every observation and prediction the pipeline sent it. The wall time only
bounds the run, so the frame grid is checked exactly."""
import os
import sys
import threading
import unittest

import rospy
import rostest
from topspin.msg import BallObservation, PredictedTrajectory

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import topspin_sync as sync  # noqa: E402


class SimTime(unittest.TestCase):
    def test_pipeline_follows_the_simulated_clock(self):
        rospy.init_node("sim_time_test")
        self.assertTrue(rospy.get_param("/use_sim_time"))
        t0 = 5000.0
        rate = rospy.get_param("/topspin/ball_simulator/rate_hz")
        clock = sync.FrameClock(rate, t0)
        obs, preds = [], []
        lock = threading.Lock()

        def on_obs(m):
            with lock:
                obs.append(m.header.stamp.to_sec())

        def on_pred(m):
            with lock:
                preds.append(m.header.stamp.to_sec())

        rospy.Subscriber("/topspin/observation", BallObservation, on_obs, queue_size=1000)
        rospy.Subscriber("/topspin/prediction", PredictedTrajectory, on_pred, queue_size=1000)
        # The simulator's manager hears the clock and this node hears the pipeline.
        manager = sync.wait_until(
            lambda: [n for n in sync.subscribers("/topspin/observation") if n != rospy.get_name()],
            60, "the pipeline subscribes /topspin/observation", poll=0.1)[0]
        sync.wait_for_connection("/clock", manager, 60, from_node=rospy.get_name())
        for topic in ("/topspin/observation", "/topspin/prediction", "/topspin/sim/frame_time"):
            sync.wait_for_connection(topic, rospy.get_name(), 60)
        # Frame by frame until the pipeline has predicted for a while (bounded: 10 s of
        # simulated time; the scene's first shot flies 0.2 s in).
        for k in range(int(10 * rate)):
            clock.step()
            with lock:
                if len(preds) > 60:
                    break
        sync.wait_received_all("/topspin/observation", rospy.get_name(), have=lambda: len(obs))
        sync.wait_received_all("/topspin/prediction", rospy.get_name(), have=lambda: len(preds))
        with lock:
            o, p = list(obs), list(preds)
        self.assertGreater(len(o), 30, "no observations under simulated time")
        self.assertGreater(len(p), 5, "no predictions under simulated time")
        sim_now = clock.now * 1e-9
        for s in o + p:
            self.assertGreaterEqual(s, t0)
            self.assertLessEqual(s, sim_now + 1e-6, "a stamp is ahead of the simulated clock")
        # Camera frames on the 150 Hz grid of simulated time: every gap a whole number of
        # periods (a dropped frame is a gap of two), the usual gap one period.
        period = 1.0 / rate
        gaps = [b - a for a, b in zip(o, o[1:])]
        for g in gaps:
            self.assertAlmostEqual(g / period, round(g / period), delta=1e-3,
                                   msg="an observation off the camera grid (gap %.9f s)" % g)
        gaps.sort()
        self.assertAlmostEqual(gaps[len(gaps) // 2], period, delta=1e-6)


if __name__ == "__main__":
    rostest.rosrun("topspin", "sim_time", SimTime, sys.argv)
