#!/usr/bin/env python3
"""rostest node: BallSimulator's image mode refuses a bad set-up with a one-line error naming
it and exits: ~render_images without ~cameras_file, ~render_images without /use_sim_time
(the simulator drives /clock, so the run must be on simulated time), and ~render_pantilt with
a bad heads' description (a head inside the table volume; head limits in the simulator's
private namespace, where the trackers would not see them); a PanTiltTracker refuses a head that
the description does not list."""
import os
import subprocess
import sys
import unittest

import rospkg
import rospy
import rostest


def run_simulator(name, *params, node="ball_simulator_node"):
    exe = subprocess.check_output(["catkin_find", "topspin", node], text=True).split()[0]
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

    def test_render_pantilt_refuses_a_head_inside_the_table(self):
        rospy.init_node("sim_render_bad_params", anonymous=True)
        rospy.set_param("/pantilt/pantilt_left", {"base_x": 0.3, "base_y": -0.2, "base_z": 0.1})
        try:
            rc, out = run_simulator("sim_bad_head_pose", "_render_pantilt:=true")
        finally:
            rospy.delete_param("/pantilt")
        self.assertNotEqual(rc, 0, out)
        self.assertIn("pantilt_left: base (0.3, -0.2, 0.1) m is inside the table volume", out)

    def test_render_pantilt_refuses_private_head_limits(self):
        rospy.init_node("sim_render_bad_params", anonymous=True)
        rc, out = run_simulator("sim_bad_private_limits", "_render_pantilt:=true",
                                "_pantilt/velocity_max:=20.0")
        self.assertNotEqual(rc, 0, out)
        self.assertIn("velocity_max: head limits and names belong in /pantilt", out)

    def test_tracker_refuses_a_head_missing_from_the_description(self):
        rospy.init_node("sim_render_bad_params", anonymous=True)
        rc, out = run_simulator("tracker_bad_head", "_head:=pantilt_middle",
                                node="pan_tilt_tracker_node")
        self.assertNotEqual(rc, 0, out)
        self.assertIn("'pantilt_middle' is not one of the heads in /pantilt/heads", out)


if __name__ == "__main__":
    rostest.rosrun("topspin", "sim_render_bad_params", SimRenderBadParams, sys.argv)
