#!/usr/bin/python3
"""rostest node: the demo scene through the nodelet pipeline for a few shots; the DemoScorer's
summary must show every shot predicted and the errors within the stated bounds (bounce point
median <= 15 mm, hit point median <= 30 mm, both 100 ms ahead of the event). With
~max_triangulation_rmse (the image mode, demo_images.test) the observations are triangulated
from rendered images and their RMSE against the truth must be within it; without it the
observations are simulated and triangulation_rmse_m must be null."""
import json
import os
import sys
import time
import unittest

import rospy
import rostest


class PipelineEndToEnd(unittest.TestCase):
    def test_every_shot_predicted_within_bounds(self):
        rospy.init_node("pipeline_e2e_test")
        path = rospy.get_param("~summary_json")
        shots = rospy.get_param("~shots")
        deadline = time.time() + rospy.get_param("~timeout", 45.0)
        while not os.path.exists(path) and time.time() < deadline:
            time.sleep(0.2)
        self.assertTrue(os.path.exists(path), "no summary written by the DemoScorer")
        time.sleep(0.2)
        with open(path) as f:
            s = json.load(f)
        rospy.loginfo("e2e summary: %s", s)
        self.assertEqual(s["shots"], shots)
        self.assertEqual(s["shots_predicted"], shots, "a shot got no prediction")
        self.assertEqual(s["shots_tracked"], shots, "a shot got no bounce or hit prediction")
        self.assertLessEqual(s["bounce_error_median_m"], rospy.get_param("~max_bounce_median"))
        self.assertLessEqual(s["hit_error_median_m"], rospy.get_param("~max_hit_median"))
        self.assertIsNotNone(s["latency_p99_s"])
        max_rmse = rospy.get_param("~max_triangulation_rmse", None)
        if max_rmse is None:
            self.assertIsNone(s["triangulation_rmse_m"])
        else:
            self.assertIsNotNone(s["triangulation_rmse_m"], "no triangulated observation scored")
            self.assertLessEqual(s["triangulation_rmse_m"], max_rmse)
            # Nearly every in-flight frame is triangulated and scored against the truth.
            self.assertGreater(s["triangulated_observations"], 60 * shots)


if __name__ == "__main__":
    rostest.rosrun("topspin", "pipeline_e2e", PipelineEndToEnd, sys.argv)
