#!/usr/bin/python3
"""rostest node: /topspin/predict_trajectory and /topspin/compute_rebound, valid and invalid
requests, on the running demo scene."""
import math
import sys
import unittest

import rospy
import rostest
from topspin.msg import BallState, PredictedTrajectory
from topspin.srv import ComputeRebound, ComputeReboundRequest, PredictTrajectory, PredictTrajectoryRequest


def given_state():
    s = BallState()
    s.header.stamp = rospy.Time(100.0)
    s.header.frame_id = "table"
    s.position.x, s.position.y, s.position.z = 1.0, 0.1, 0.35
    s.velocity.x, s.velocity.y, s.velocity.z = -5.0, 0.0, 1.0
    s.spin.y = -100.0
    s.spin_valid = True
    cov = [0.0] * 81
    for i in range(9):
        cov[i * 9 + i] = 1e-4
    s.covariance = cov
    return s


class Services(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("services_test")
        rospy.wait_for_service("/topspin/predict_trajectory", timeout=20)
        rospy.wait_for_service("/topspin/compute_rebound", timeout=20)
        cls.predict = rospy.ServiceProxy("/topspin/predict_trajectory", PredictTrajectory)
        cls.rebound = rospy.ServiceProxy("/topspin/compute_rebound", ComputeRebound)

    def request(self, **kw):
        r = PredictTrajectoryRequest()
        r.use_latest = False
        r.state = given_state()
        r.horizon = 1.5
        r.plane_axis = PredictedTrajectory.PLANE_X
        r.plane_value = -1.37
        r.plane_enabled = True
        for k, v in kw.items():
            setattr(r, k, v)
        return r

    def test_predict_from_a_given_state(self):
        res = self.predict(self.request())
        self.assertTrue(res.success, res.message)
        t = res.trajectory
        self.assertGreater(len(t.positions), 10)
        self.assertEqual(len(t.positions), len(t.times))
        self.assertTrue(t.has_bounce and t.bounce_on_table)
        self.assertLess(t.bounce.position.x, 0.0)
        self.assertTrue(t.has_hit)
        self.assertAlmostEqual(t.hit.position.x, -1.37, places=3)
        self.assertGreater(t.hit.header.stamp.to_sec(), t.bounce.header.stamp.to_sec())
        self.assertGreater(t.hit_covariance[4], 0.0)  # y variance (x is fixed by the plane)

    def test_predict_from_the_latest_state(self):
        rospy.wait_for_message("/topspin/state", BallState, timeout=20)
        res = self.predict(self.request(use_latest=True))
        self.assertTrue(res.success, res.message)
        self.assertGreater(len(res.trajectory.positions), 0)

    def test_a_bad_request_fails_with_a_reason(self):
        res = self.predict(self.request(horizon=0.0))
        self.assertFalse(res.success)
        self.assertIn("horizon", res.message)
        bad = given_state()
        bad.velocity.x = float("nan")
        res = self.predict(self.request(state=bad))
        self.assertFalse(res.success)
        self.assertIn("velocity", res.message)
        res = self.predict(self.request(plane_axis=7))
        self.assertFalse(res.success)
        self.assertIn("plane_axis", res.message)
        bad = given_state()
        bad.covariance = [1.0] + [0.0] * 79 + [-1.0]
        res = self.predict(self.request(state=bad))
        self.assertFalse(res.success)
        self.assertIn("covariance", res.message)
        bad = given_state()
        bad.header.frame_id = "camera"
        res = self.predict(self.request(state=bad))
        self.assertFalse(res.success)
        self.assertIn("frame_id", res.message)

    def test_hitting_plane_is_a_live_tunable(self):
        import dynamic_reconfigure.client
        client = dynamic_reconfigure.client.Client("/topspin/trajectory_prediction", timeout=20)
        client.update_configuration({"hit_plane_value": -1.1})
        try:
            deadline = rospy.Time.now() + rospy.Duration(15)
            seen = None
            while rospy.Time.now() < deadline:
                p = rospy.wait_for_message("/topspin/prediction", PredictedTrajectory, timeout=15)
                if p.has_hit and abs(p.plane_value + 1.1) < 1e-9:
                    seen = p
                    break
            self.assertIsNotNone(seen, "the new hitting plane was not used")
            self.assertAlmostEqual(seen.hit.position.x, -1.1, places=3)
            # Out of range: dynamic_reconfigure clamps to the documented range [-3, 3] m.
            cfg = client.update_configuration({"hit_plane_value": -7.0})
            self.assertGreaterEqual(cfg["hit_plane_value"], -3.0)
        finally:
            client.update_configuration({"hit_plane_value": -1.37})

    def test_compute_rebound(self):
        r = ComputeReboundRequest()
        r.velocity.x, r.velocity.z = -4.0, -3.0
        r.spin.y = -150.0
        res = self.rebound(r)
        self.assertTrue(res.success, res.message)
        self.assertGreater(res.velocity_out.z, 2.0)
        self.assertLess(res.velocity_out.z, 3.0)
        self.assertLess(res.velocity_out.x, 0.0)
        r.velocity.z = 1.0
        res = self.rebound(r)
        self.assertFalse(res.success)
        self.assertIn("velocity.z", res.message)
        r.velocity.z = -3.0
        r.spin.x = float("inf")
        res = self.rebound(r)
        self.assertFalse(res.success)
        self.assertIn("finite", res.message)


if __name__ == "__main__":
    rostest.rosrun("topspin", "services", Services, sys.argv)
