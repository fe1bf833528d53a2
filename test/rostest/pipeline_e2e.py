#!/usr/bin/python3
"""rostest node: the demo scene through the nodelet pipeline for a few shots; the DemoScorer's
summary must show every shot predicted and the errors within the stated bounds (bounce point
median <= 15 mm, hit point median <= 30 mm, both 100 ms ahead of the event). With
~max_triangulation_rmse (the image mode, demo_images.test) the observations are triangulated
from rendered images and their RMSE against the truth must be within it; without it the
observations are simulated and triangulation_rmse_m must be null. With the pan-tilt heads
(robot_pipeline.test) ~min_tracking_frames locked tracker frames, ~min_spin_brand_share of the
spin messages from the brand and ~max_spin_rate_error_median_pct show the heads and the brand
wired into the filter; ~publishers ([topic, node] pairs) names nodes that must publish a topic.

Synchronised (docs/design/testing.md): the simulator runs with ~wait_for_start; this node
starts it once every nodelet of the run (~nodelets) is loaded in the manager (so connected),
and reads the summary when the scorer has written it
(written atomically; ~timeout is only the failure bound)."""
import json
import os
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import topspin_sync as sync  # noqa: E402


class PipelineEndToEnd(unittest.TestCase):
    def test_every_shot_predicted_within_bounds(self):
        rospy.init_node("pipeline_e2e_test")
        path = rospy.get_param("~summary_json")
        shots = rospy.get_param("~shots")
        timeout = rospy.get_param("~timeout", 60.0)
        sync.wait_for_nodelets(rospy.get_param("~nodelets"), "/topspin/topspin_manager")
        for topic, node in rospy.get_param("~publishers", []):
            sync.wait_until(lambda: node in sync.publishers(topic), 30.0,
                            "%s publishing %s" % (node, topic), 0.1)
        start = sync.start_simulator()
        sync.wait_until(lambda: os.path.exists(path), timeout, "the DemoScorer's summary", 0.1)
        start.unregister()
        with open(path) as f:
            s = json.load(f)
        rospy.loginfo("e2e summary: %s", s)
        self.assertEqual(s["shots"], shots)
        self.assertEqual(s["shots_predicted"], shots, "a shot got no prediction")
        self.assertEqual(s["shots_tracked"], shots, "a shot got no bounce or hit prediction")
        self.assertLessEqual(s["bounce_error_median_m"], rospy.get_param("~max_bounce_median"))
        self.assertLessEqual(s["hit_error_median_m"], rospy.get_param("~max_hit_median"))
        self.assertIsNotNone(s["latency_p99_s"])
        min_landed = rospy.get_param("~min_returns_landed", None)
        if min_landed is not None:
            # The BallSimulator executed the ReturnPlanner's commands and the DemoScorer scored
            # the landings it reported (null keys when nothing was executed).
            self.assertIsNotNone(s["returns_landed"], "no return executed")
            self.assertGreaterEqual(s["returns_landed"], min_landed)
            self.assertIsNotNone(s["return_landing_error_median_m"])
            self.assertLessEqual(s["return_landing_error_median_m"],
                                 rospy.get_param("~max_return_landing_median"))
            self.assertIsNotNone(s["plan_time_p99_s"])
        max_rmse = rospy.get_param("~max_triangulation_rmse", None)
        if max_rmse is None:
            self.assertIsNone(s["triangulation_rmse_m"])
        else:
            self.assertIsNotNone(s["triangulation_rmse_m"], "no triangulated observation scored")
            self.assertLessEqual(s["triangulation_rmse_m"], max_rmse)
            # Nearly every in-flight frame is triangulated and scored against the truth.
            self.assertGreater(s["triangulated_observations"], 60 * shots)
        min_tracking = rospy.get_param("~min_tracking_frames", None)
        if min_tracking is not None:
            self.assertGreaterEqual(s["tracking_frames"], min_tracking, "the heads did not track")
            self.assertGreaterEqual(s["spin_brand_share"], rospy.get_param("~min_spin_brand_share"),
                                    "the spin did not come from the brand")
            self.assertIsNotNone(s["spin_rate_error_median_pct"], "the predictions carry no spin")
            self.assertLessEqual(s["spin_rate_error_median_pct"],
                                 rospy.get_param("~max_spin_rate_error_median_pct"))


if __name__ == "__main__":
    rostest.rosrun("topspin", "pipeline_e2e", PipelineEndToEnd, sys.argv)
