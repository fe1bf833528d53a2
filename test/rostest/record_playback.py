#!/usr/bin/python3
"""rostest node: rosbag record of the live pipeline, then rosbag play of the recorded
observations into a second pipeline (namespace /replay): the replayed predictions equal the
recorded ones, prediction by prediction (matched by the observation stamp).

Synchronised, never timed (docs/design/testing.md): the launch runs on simulated time and this
node drives /clock in lockstep with the recorder (FrameClock): it advances the clock one
camera frame, waits for the simulator's time reference of that frame (sim/frame_time: its
observation, if any, is queued to every subscriber) and then until the recorder has received
every observation and prediction sent to it, so a starved recorder can never meet a burst
(rosbag record's subscriber queue is a fixed 100 messages: 54 observations were lost once
under stress-ng when the live run was on the wall clock). The simulator waits for the start
trigger (~wait_for_start) until the recorder, the live pipeline and this node are connected;
the bag is closed once the recorder has every observation and prediction its publishers sent
it, after the live pipeline has answered a sentinel queued behind the last observation
(topspin_sync.Drain); the replay is compared once the replay pipeline has every played
observation and has answered its sentinel, and this node has every prediction it sent."""
import os
import signal
import subprocess
import sys
import tempfile
import threading
import unittest

import rosbag
import rospy
import rostest
from std_msgs.msg import Int32
from topspin.msg import BallObservation, PredictedTrajectory, ShotTruth

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import topspin_sync as sync  # noqa: E402

RECORDER = "/record_playback_recorder"
PLAYER = "/record_playback_player"


def key(p):
    return p.header.stamp.to_nsec()


def summary(p):
    return (p.has_bounce, p.bounce.position.x, p.bounce.position.y, p.has_hit, p.hit.position.y,
            p.hit.position.z, len(p.positions))


class Collector:
    """Messages this node received, by topic, under one lock."""

    def __init__(self):
        self.lock = threading.Lock()
        self.items = {}

    def add(self, name):
        self.items[name] = []
        return lambda m: self._on(name, m)

    def _on(self, name, m):
        with self.lock:
            self.items[name].append(m)

    def get(self, name):
        with self.lock:
            return list(self.items[name])


class RecordPlayback(unittest.TestCase):
    def manager_of(self, topic):
        """The node (nodelet manager) whose nodelet subscribes `topic`, besides the tools (once
        it has registered: the nodelets load while this node starts)."""
        def one():
            nodes = [n for n in sync.subscribers(topic) if n not in (RECORDER, self.me)]
            return nodes if len(nodes) == 1 else None
        return sync.wait_until(one, 60, "one pipeline subscribes %s" % topic, poll=0.1)[0]

    def test_playback_gives_the_same_predictions(self):
        rospy.init_node("record_playback_test")
        self.me = rospy.get_name()
        self.assertTrue(rospy.get_param("/use_sim_time", False),
                        "record_playback.test runs on simulated time (this node drives /clock)")
        clock = sync.FrameClock(rospy.get_param("/topspin/ball_simulator/rate_hz"))
        self.got = got = Collector()
        rospy.Subscriber("/topspin/observation", BallObservation, got.add("obs"), queue_size=10000)
        rospy.Subscriber("/replay/prediction", PredictedTrajectory, got.add("replay"),
                         queue_size=10000)
        finished = threading.Event()
        rospy.Subscriber("/topspin/sim/finished", Int32, lambda m: finished.set())
        rospy.Subscriber("/topspin/sim/truth", ShotTruth, got.add("truth"), queue_size=100)

        bag_path = os.path.join(tempfile.mkdtemp(prefix="topspin_bag_"), "run.bag")
        rec = subprocess.Popen(["rosbag", "record", "-O", bag_path, "/topspin/observation",
                                "/topspin/prediction", "__name:=" + RECORDER.strip("/")],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
        try:
            # Everyone that must see the first observation is connected before it flies.
            live = self.manager_of("/topspin/observation")
            drain_live = sync.Drain("/topspin/spin", live, kind="spin")
            drain_live.connect()
            for topic, node in (("/topspin/observation", RECORDER), ("/topspin/prediction", RECORDER),
                                ("/topspin/observation", live), ("/topspin/observation", self.me),
                                ("/topspin/sim/finished", self.me), ("/topspin/sim/truth", self.me),
                                ("/topspin/sim/frame_time", self.me), ("/clock", live),
                                ("/clock", RECORDER)):
                sync.wait_for_connection(topic, node, timeout=60)
            self.assertFalse(got.get("obs"), "the simulator flew before the start trigger")
            start = sync.start_simulator()
            # Lockstep: a frame, then the recorder has everything sent to it so far. The
            # predictions of a frame may come a frame or two later (the pipeline's own
            # thread): the recorder is never more than that behind.
            recorder_has_all = sync.CaughtUp(RECORDER, ["/topspin/observation",
                                                        "/topspin/prediction"], live)
            steps = 0
            while not finished.is_set():
                self.assertLess(steps, 20000, "the simulator did not finish its 3 shots in "
                                "%d frames" % steps)
                clock.step()
                sync.wait_until(recorder_has_all, 60, "the recorder has every observation and "
                                "prediction of the frames up to %.6f s" % (clock.now * 1e-9),
                                poll=0.002)
                steps += 1
            rospy.loginfo("lockstep: %d frames, %d time references", steps, clock.frames)
            # This node has every observation (so it knows the last one), the live pipeline has
            # processed all of them, the recorder has all of them and every prediction.
            n_live = sync.wait_received_all("/topspin/observation", self.me,
                                            have=lambda: len(got.get("obs")))
            drain_live.drain()
            n_rec_obs = sync.wait_received_all("/topspin/observation", RECORDER)
            n_rec_pred = sync.wait_received_all("/topspin/prediction", RECORDER)
            start.unregister()
        finally:
            # The `rosbag record` wrapper runs the recorder as a child: signal the whole group.
            os.killpg(rec.pid, signal.SIGINT)
            rec.wait(timeout=30)
        # The recorder child may still be closing (run.bag.active -> run.bag) when the wrapper
        # has exited: the rename is the event, bounded.
        sync.wait_until(lambda: os.path.exists(bag_path), 30, "rosbag record closed the bag")
        recorded = {}
        n_obs = 0
        stamps = []
        obs_stamps = []
        with rosbag.Bag(bag_path) as bag:
            for topic, msg, _ in bag.read_messages():
                if topic == "/topspin/prediction":
                    recorded[key(msg)] = summary(msg)
                    stamps.append(msg.header.stamp.to_sec())
                else:
                    n_obs += 1
                    obs_stamps.append(msg.header.stamp.to_sec())
        rospy.loginfo("live: %d observations; the bag %d observations (the recorder received %d) "
                      "and %d predictions", n_live, n_obs, n_rec_obs, n_rec_pred)
        self.assertEqual(n_obs, n_live, "the bag lacks observations the simulator published")
        self.assertEqual(sync.dropped(live, "/topspin/observation"), 0,
                         "the live pipeline dropped observations from its queue")
        self.assertEqual(len(recorded), n_rec_pred, "the bag lacks predictions")
        # Every shot predicted (the filter may restart within a shot: its trajectory ids are
        # tracks, not shots; the truth gives each shot's flight).
        sync.wait_received_all("/topspin/sim/truth", self.me, have=lambda: len(got.get("truth")))
        self.assertEqual(len(got.get("truth")), 3, "the simulator's shots")
        # Each shot's observations in the bag (a pause of more than 0.2 s between two
        # observations separates shots; the scene pauses 0.4 s) hold at least one prediction
        # stamped at one of them. (A check against the truth's launch..end windows failed once
        # at low load with every shot's observations predicted: the windows, not the pipeline.)
        # A segment shorter than the filter's min_track_length (5) is not a shot: under
        # stress-ng the real-time simulator once stalled > 0.2 s at the end of a flight and its
        # last two observations came alone, each after a gap above max_gap (a new track that
        # cannot be predicted from one observation).
        obs_stamps.sort()
        segments = [[obs_stamps[0], obs_stamps[0], 1]] if obs_stamps else []
        for t in obs_stamps[1:]:
            if t - segments[-1][1] > 0.2:
                segments.append([t, t, 1])
            else:
                segments[-1][1] = t
                segments[-1][2] += 1
        flights = [(a, b) for a, b, n in segments if n >= 5]
        self.assertEqual(len(flights), 3, "observed flights in the bag (start, end, "
                         "observations): %s" % segments)
        for a, b in flights:
            self.assertTrue(any(a - 1e-6 <= s <= b + 1e-6 for s in stamps),
                            "no prediction in the flight observed %.3f-%.3f s" % (a, b))

        # The replay: the player waits for the replay pipeline's subscription and stays alive
        # (-k) until that pipeline has received every observation (a player that exits may take
        # its unsent queue with it); --queue: nothing dropped at the player when the replay
        # falls behind on a loaded machine.
        replay = self.manager_of("/replay/observation")
        drain_replay = sync.Drain("/replay/spin", replay,
                                  {"/replay/prediction": lambda: len(got.get("replay"))},
                                  kind="spin")
        drain_replay.connect()
        play = subprocess.Popen(["rosbag", "play", "-q", "-k", "--wait-for-subscribers",
                                 "--queue=100000", bag_path, "--topics", "/topspin/observation",
                                 "/topspin/observation:=/replay/observation",
                                 "__name:=" + PLAYER.strip("/")], stdout=subprocess.DEVNULL,
                                start_new_session=True)
        try:
            sync.wait_until(lambda: sync.sent_to("/replay/observation", replay) == n_obs and
                            sync.received(replay, "/replay/observation") == n_obs, 120,
                            "the replay pipeline received the %d played observations" % n_obs)
        finally:
            os.killpg(play.pid, signal.SIGINT)
            play.wait(timeout=30)
        drain_replay.drain()
        self.assertEqual(sync.dropped(replay, "/replay/observation"), 0,
                         "the replay pipeline dropped observations from its queue")
        n_replayed = sync.wait_received_all("/replay/prediction", self.me)  # drained: all here
        replayed = {key(m): summary(m) for m in got.get("replay")}
        rospy.loginfo("recorded %d predictions, replayed %d", len(recorded), len(replayed))
        self.assertEqual(len(replayed), n_replayed)
        self.assertEqual(set(replayed.keys()), set(recorded.keys()),
                         "the replay predicted at other observations than the live run")
        for k, v in recorded.items():
            for a, b in zip(v, replayed[k]):
                self.assertAlmostEqual(a, b, places=9, msg="prediction at stamp %d differs" % k)


if __name__ == "__main__":
    rostest.rosrun("topspin", "record_playback", RecordPlayback, sys.argv)
