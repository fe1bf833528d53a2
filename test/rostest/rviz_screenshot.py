#!/usr/bin/python3
"""rostest node: starts rviz with rviz/topspin.rviz under Xvfb while the demo scene runs (the whole
system: stereo images, the pan-tilt heads, the brand spin), takes screenshots (imagemagick
`import`) and checks the full demo view in one screenshot:
- the predicted arc's colour (pure green, bridge::kArcColour) where the arc is: over the table
  (its dark-blue surface) and spread along its length, as a ball flying over the table draws it;
- the observations of the flight (yellow points, bridge::observationMarker);
- the spin arrow on the ball (magenta, bridge::kSpinColour);
- a pan-tilt head's line of sight while it sees the ball (cyan, bridge::kSightColour).
A broken config (wrong topic, wrong fixed frame, wrong view, a display missing) or a marker not
drawn fails.

Polled, not timed (docs/design/testing.md): screenshots are taken one after the other until one
shows all of them (rviz up, the markers in, a shot in flight), failure bound ~wait; the checks
then run on that screenshot."""
import os
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest


# Smallest pixel counts of each marker in a screenshot showing it (at 200 px/m: the arc 2 cm
# wide, the points 1.5 cm, the arrows 1-1.2 cm).
MIN_PIXELS = {"table": 5000, "arc": 100, "observations": 10, "spin": 20, "sight": 50}


def counts(img):
    """Pixels of each marker's colour in an RGB float image."""
    r, g, b = img[:, :, 0], img[:, :, 1], img[:, :, 2]
    return {
        "observations": int(((r > 0.8) & (g > 0.7) & (b < 0.3)).sum()),   # (1, 0.9, 0.1)
        # The arrows are lit meshes: their shaded sides are darker than the flat colour.
        "spin": int(((r > 0.45) & (b > 0.45) & (g < 0.25)).sum()),        # (1, 0, 1)
        "sight": int(((g > 0.45) & (b > 0.45) & (r < 0.25)).sum()),       # (0, 0.9, 0.9)
    }


def analyse(path):
    """(table pixels, arc pixels, arc inside the table's box share, arc length / table length,
    {marker: pixels} of the other markers) of a screenshot; None while it cannot be read (being
    written)."""
    import matplotlib.image as mpimg
    try:
        img = mpimg.imread(path)
    except (OSError, SyntaxError, ValueError):
        return None
    if img.ndim == 2:  # a grey screen (rviz not drawn yet) is saved as a grey image
        return 0, 0, 0.0, 0.0, {}
    img = img[:, :, :3]
    if img.dtype != "float32" and img.max() > 1.0:
        img = img / 255.0
    r, g, b = img[:, :, 0], img[:, :, 1], img[:, :, 2]
    green = (g > 0.6) & (r < 0.35) & (b < 0.35)
    # The table surface colour (0.05, 0.15, 0.45) shaded by the light: dark blue.
    blue = (b > 0.25) & (b > 1.8 * r) & (b > 1.5 * g) & (g < 0.45)
    n_green, n_blue = int(green.sum()), int(blue.sum())
    others = counts(img)
    if n_green == 0 or n_blue == 0:
        return n_blue, n_green, 0.0, 0.0, others
    ys, xs = green.nonzero()
    tys, txs = blue.nonzero()
    tx0, tx1, ty0, ty1 = txs.min(), txs.max(), tys.min(), tys.max()
    margin_x = 0.3 * (tx1 - tx0)
    margin_y = 0.6 * (ty1 - ty0)
    inside = ((xs > tx0 - margin_x) & (xs < tx1 + margin_x) &
              (ys > ty0 - margin_y) & (ys < ty1 + margin_y))
    return (n_blue, n_green, float(inside.mean()), float(xs.max() - xs.min()) / max(1, tx1 - tx0),
            others)


def complete(a):
    """The markers a screenshot lacks (empty: it shows the full view)."""
    n_blue, n_green, _, _, others = a
    have = dict(others, table=n_blue, arc=n_green)
    return [k for k, n in MIN_PIXELS.items() if have.get(k, 0) < n]


class RvizScreenshot(unittest.TestCase):
    def test_full_demo_view(self):
        rospy.init_node("rviz_screenshot_test")
        config = rospy.get_param("~config")
        bound = rospy.get_param("~wait", 60.0)
        out = tempfile.mkdtemp(prefix="topspin_rviz_")
        stop = os.path.join(out, "stop")
        # One X server for rviz and the screenshots; shot_N.png one after the other (each
        # written to a temporary name first) until the test node creates `stop`.
        script = ("rviz -d '%s' >'%s/rviz.log' 2>&1 & pid=$!; n=0; "
                  "while [ ! -e '%s' ] && kill -0 $pid 2>/dev/null; do "
                  "import -window root '%s/tmp.png' && mv '%s/tmp.png' '%s/shot_'$n'.png'; "
                  "n=$((n+1)); sleep 0.3; done; kill $pid; wait $pid 2>/dev/null; true"
                  % (config, out, stop, out, out, out))
        x = subprocess.Popen(["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", "sh", "-c", script])
        found, seen, last = None, 0, None
        deadline = time.monotonic() + bound
        try:
            while found is None and time.monotonic() < deadline and x.poll() is None:
                path = os.path.join(out, "shot_%d.png" % seen)
                if not os.path.exists(path):
                    time.sleep(0.05)
                    continue
                seen += 1
                a = analyse(path)
                if a is None:
                    continue
                last = (path, a)
                if not complete(a):
                    found = last
        finally:
            open(stop, "w").close()
            x.wait(timeout=60)
        self.assertGreater(seen, 0, "no screenshot was taken (see %s)" % out)
        rospy.loginfo("rviz: %d screenshots, last %s", seen, last)
        self.assertIsNotNone(found, "no screenshot in %.0f s shows the full view: the last lacks "
                             "%s (%s)" % (bound, complete(last[1]) if last else "-", last))
        shot, (n_blue, n_green, inside, length, others) = found
        rospy.loginfo("rviz screenshot %s: %d arc pixels, %d table pixels, %s", shot, n_green,
                      n_blue, others)
        keep = rospy.get_param("~keep", "")
        if keep:  # the README's picture (docs/results/demo.md)
            import shutil
            shutil.copyfile(shot, keep)
        self.assertGreater(inside, 0.8, "the arc is not over the table (see %s)" % shot)
        # A flight along the table draws a long arc: it spans a good part of the table length.
        self.assertGreater(length, 0.3,
                           "the arc is too short to be the predicted flight (see %s)" % shot)


if __name__ == "__main__":
    rostest.rosrun("topspin", "rviz_screenshot", RvizScreenshot, sys.argv)
