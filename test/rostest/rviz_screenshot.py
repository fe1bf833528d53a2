#!/usr/bin/python3
"""rostest node: starts rviz with rviz/topspin.rviz under Xvfb while the demo scene runs, takes
a screenshot (imagemagick `import`) and checks that the predicted arc's colour (pure green,
bridge::kArcColour) appears where the arc is: over the table (its dark-blue surface) and spread
along its length, as a ball flying over the table draws it. A broken config (wrong topic, wrong
fixed frame, wrong view, arc not drawn) fails."""
import os
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest


class RvizScreenshot(unittest.TestCase):
    def test_arc_is_drawn_over_the_table(self):
        rospy.init_node("rviz_screenshot_test")
        config = rospy.get_param("~config")
        wait = rospy.get_param("~wait", 12.0)
        out = tempfile.mkdtemp(prefix="topspin_rviz_")
        shot = os.path.join(out, "shot.png")
        script = ("rviz -d '%s' >'%s/rviz.log' 2>&1 & pid=$!; sleep %f; "
                  "import -window root '%s'; kill $pid; wait $pid 2>/dev/null; true"
                  % (config, out, wait, shot))
        subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", "sh", "-c", script],
                       check=True, timeout=wait + 60)
        self.assertTrue(os.path.exists(shot), "no screenshot was taken")
        import matplotlib.image as mpimg
        img = mpimg.imread(shot)[:, :, :3]
        if img.dtype != "float32" and img.max() > 1.0:
            img = img / 255.0
        r, g, b = img[:, :, 0], img[:, :, 1], img[:, :, 2]
        green = (g > 0.6) & (r < 0.35) & (b < 0.35)
        # The table surface colour (0.05, 0.15, 0.45) shaded by the light: dark blue.
        blue = (b > 0.25) & (b > 1.8 * r) & (b > 1.5 * g) & (g < 0.45)
        n_green, n_blue = int(green.sum()), int(blue.sum())
        rospy.loginfo("rviz screenshot %s: %d arc pixels, %d table pixels", shot, n_green, n_blue)
        self.assertGreater(n_blue, 5000, "the table is not drawn (see %s)" % shot)
        self.assertGreater(n_green, 100, "the predicted arc is not drawn (see %s)" % shot)
        ys, xs = green.nonzero()
        tys, txs = blue.nonzero()
        tx0, tx1, ty0, ty1 = txs.min(), txs.max(), tys.min(), tys.max()
        margin_x = 0.3 * (tx1 - tx0)
        margin_y = 0.6 * (ty1 - ty0)
        inside = ((xs > tx0 - margin_x) & (xs < tx1 + margin_x) &
                  (ys > ty0 - margin_y) & (ys < ty1 + margin_y))
        self.assertGreater(inside.mean(), 0.8, "the arc is not over the table (see %s)" % shot)
        # A flight along the table draws a long arc: it spans a good part of the table length.
        self.assertGreater(xs.max() - xs.min(), 0.3 * (tx1 - tx0),
                           "the arc is too short to be the predicted flight (see %s)" % shot)


if __name__ == "__main__":
    rostest.rosrun("topspin", "rviz_screenshot", RvizScreenshot, sys.argv)
