#!/usr/bin/python3
"""rostest node: rosbag record of the live pipeline, then rosbag play of the recorded
observations into a second pipeline (namespace /replay): the replayed predictions equal the
recorded ones, prediction by prediction (matched by the observation stamp)."""
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rosbag
import rospy
import rostest
from std_msgs.msg import Int32
from topspin.msg import PredictedTrajectory


def key(p):
    return p.header.stamp.to_nsec()


def summary(p):
    return (p.has_bounce, p.bounce.position.x, p.bounce.position.y, p.has_hit, p.hit.position.y,
            p.hit.position.z, len(p.positions))


class RecordPlayback(unittest.TestCase):
    def test_playback_gives_the_same_predictions(self):
        rospy.init_node("record_playback_test")
        bag_path = os.path.join(tempfile.mkdtemp(prefix="topspin_bag_"), "run.bag")
        rec = subprocess.Popen(["rosbag", "record", "-O", bag_path, "/topspin/observation",
                                "/topspin/prediction", "__name:=record_playback_recorder"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
        try:
            rospy.wait_for_message("/topspin/sim/finished", Int32, timeout=45)
            time.sleep(1.0)
        finally:
            # The `rosbag record` wrapper runs the recorder as a child: signal the whole group.
            os.killpg(rec.pid, signal.SIGINT)
            rec.wait(timeout=20)
        # The recorder child may still be closing (run.bag.active -> run.bag) when the wrapper
        # has exited: wait for the rename, bounded.
        deadline = time.time() + 15.0
        while not os.path.exists(bag_path) and time.time() < deadline:
            time.sleep(0.1)
        self.assertTrue(os.path.exists(bag_path), "rosbag record wrote no bag")
        recorded = {}
        n_obs = 0
        with rosbag.Bag(bag_path) as bag:
            for topic, msg, _ in bag.read_messages():
                if topic == "/topspin/prediction":
                    recorded[key(msg)] = summary(msg)
                else:
                    n_obs += 1
        self.assertGreater(n_obs, 100)
        self.assertGreater(len(recorded), 50)

        replayed = {}
        lock = threading.Lock()

        def on_pred(m):
            with lock:
                replayed[key(m)] = summary(m)

        rospy.Subscriber("/replay/prediction", PredictedTrajectory, on_pred, queue_size=5000)
        time.sleep(1.0)
        # --wait-for-subscribers (and -d after advertising): the replay pipeline is connected
        # before the first observation (a lost first observation starts the replayed filter a
        # frame late and its predictions differ). --queue: no observation dropped at the
        # player when the replay falls behind on a loaded machine (the default 100; a CI run
        # under load replayed 292 of 314 predictions).
        subprocess.run(["rosbag", "play", "-q", "-d", "1", "--wait-for-subscribers",
                        "--queue=100000", bag_path, "--topics",
                        "/topspin/observation",
                        "/topspin/observation:=/replay/observation",
                        "__name:=record_playback_player"], check=True, timeout=60,
                       stdout=subprocess.DEVNULL)
        time.sleep(1.5)
        with lock:
            got = dict(replayed)
        rospy.loginfo("recorded %d predictions, replayed %d", len(recorded), len(got))
        self.assertEqual(set(got.keys()), set(recorded.keys()),
                         "the replay predicted at other observations than the live run")
        for k, v in recorded.items():
            for a, b in zip(v, got[k]):
                self.assertAlmostEqual(a, b, places=9, msg="prediction at stamp %d differs" % k)


if __name__ == "__main__":
    rostest.rosrun("topspin", "record_playback", RecordPlayback, sys.argv)
