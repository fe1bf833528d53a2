#!/usr/bin/env python3
"""rostest node: BallSimulator's image mode refuses a bad set-up with a one-line error naming
it and exits: ~render_images without ~cameras_file, and ~render_images without /use_sim_time
(the simulator drives /clock, so the run must be on simulated time)."""
import os
import subprocess
import sys
import unittest

import rospkg
import rospy
import rostest


def run_simulator(name, *params):
    exe = subprocess.check_output(["catkin_find", "topspin", "ball_simulator_node"],
                                  text=True).split()[0]
    p = subprocess.run([exe, "__name:=" + name] + list(params), capture_output=True, text=True,
                       timeout=30)
    return p.returncode, p.stdout + p.stderr


class SimRenderBadParams(unittest.TestCase):
    def test_render_images_needs_cameras_file(self):
        rospy.init_node("sim_render_bad_params", anonymous=True)
        rc, out = run_simulator("sim_bad_no_cameras", "_render_images:=true")
        self.assertNotEqual(rc, 0, out)
        self.assertIn("~render_images needs ~cameras_file", out)

    def test_render_images_needs_sim_time(self):
        self.assertFalse(rospy.get_param("/use_sim_time", False))
        cameras = os.path.join(rospkg.RosPack().get_path("topspin"), "config", "cameras.yaml")
        rc, out = run_simulator("sim_bad_wall_clock", "_render_images:=true",
                                "_cameras_file:=" + cameras)
        self.assertNotEqual(rc, 0, out)
        self.assertIn("set /use_sim_time true", out)


if __name__ == "__main__":
    rostest.rosrun("topspin", "sim_render_bad_params", SimRenderBadParams, sys.argv)
