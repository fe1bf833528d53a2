#!/usr/bin/python3
"""rostest node (issue 8): a bag of simulated observations (`topspin simulate`, default world)
is played with --clock into two pipelines on /use_sim_time: /topspin with the world's model and
/wrong with zhang2014. While the bag plays, dynamic_reconfigure moves /topspin's hitting plane;
the predictions after the change carry the new plane and hit it there, those before the old.
The run is recorded, and `topspin bench playback` scores each pipeline's recorded predictions
against the later observations in that bag: finite, small for the matched model, larger for the
wrong one; a missing topic is a one-line error.

Synchronised (docs/design/testing.md): the recorder is connected to both pipelines' predictions
before the bag plays; the player stays alive (-k) until both pipelines have received every
observation; the bag is closed once both pipelines answered a sentinel behind them and the
recorder has every prediction they sent."""
import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import topspin_sync as sync  # noqa: E402
import dynamic_reconfigure.client
import roslib.packages
import rosbag
import rospy
import rostest
from topspin.msg import BallObservation, PredictedTrajectory

NEW_PLANE = -1.1


def tool():
    found = roslib.packages.find_node("topspin", "topspin")
    if not found:
        raise RuntimeError("the topspin tool is not built")
    return found[0]


def make_input_bag(path, csv_path):
    """Observations of every simulated shot, shots 0.5 s apart, on both pipelines' topics."""
    rows = list(csv.DictReader(open(csv_path)))
    shots = {}
    for r in rows:
        shots.setdefault(r["trajectory"], []).append(r)
    t_next = 100.0
    n = 0
    with rosbag.Bag(path, "w") as bag:
        for rs in shots.values():
            t0 = float(rs[0]["t"])
            for r in rs:
                m = BallObservation()
                stamp = rospy.Time.from_sec(t_next + float(r["t"]) - t0)
                m.header.stamp = stamp
                m.header.frame_id = "table"
                m.position.x, m.position.y, m.position.z = (float(r[k]) for k in "xyz")
                m.position_covariance = [4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 4e-6]
                m.source = "bag"
                bag.write("/topspin/observation", m, stamp)
                bag.write("/wrong/observation", m, stamp)
                n += 1
            t_next = stamp.to_sec() + 0.5
    return n, t_next


def bench(bag, topic, out_json):
    # Predictions from the filter's first 25 observations of a flight are its start-up.
    return subprocess.run([tool(), "bench", "playback", "--bag", bag, "--prediction-topic", topic,
                           "--min-observed", "25", "--json", out_json], capture_output=True,
                          text=True, timeout=60)


class PlaybackBench(unittest.TestCase):
    def test_reconfigure_while_playing_and_bench_scores(self):
        rospy.init_node("playback_bench_test")
        self.assertTrue(rospy.get_param("/use_sim_time"))
        d = tempfile.mkdtemp(prefix="topspin_playback_")
        sim_csv, in_bag, out_bag = (os.path.join(d, f) for f in ("sim.csv", "in.bag", "run.bag"))
        subprocess.run([tool(), "simulate", "--out", sim_csv, "--shots", "6", "--seed", "5",
                        "--speed-min", "5", "--speed-max", "8", "--serve-fraction", "0",
                        "--spin-max", "200"], check=True, timeout=60, stdout=subprocess.DEVNULL)
        n_obs, t_end = make_input_bag(in_bag, sim_csv)
        self.assertGreater(n_obs, 200)

        preds = []  # (observation stamp, plane_value, has_hit, hit x) of /topspin
        lock = threading.Lock()

        def on_pred(m):
            with lock:
                preds.append((m.header.stamp.to_sec(), m.plane_value, m.has_hit, m.hit.position.x))

        rospy.Subscriber("/topspin/prediction", PredictedTrajectory, on_pred, queue_size=5000)
        client = dynamic_reconfigure.client.Client("/topspin/trajectory_prediction", timeout=20)
        self.assertAlmostEqual(client.get_configuration(timeout=10)["hit_plane_value"], -1.37)
        rec = subprocess.Popen(["rosbag", "record", "-O", out_bag, "/topspin/observation",
                                "/topspin/prediction", "/wrong/prediction",
                                "__name:=playback_bench_recorder"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
        recorder = "/playback_bench_recorder"
        managers = {}
        for ns in ("/topspin", "/wrong"):
            managers[ns] = sync.wait_until(
                lambda: [n for n in sync.subscribers(ns + "/observation") if n != recorder],
                60, "the %s pipeline subscribes its observations" % ns, poll=0.1)[0]
            sync.wait_for_connection(ns + "/prediction", recorder, 60)
        drains = {ns: sync.Drain(ns + "/spin", managers[ns], kind="spin") for ns in managers}
        for drain in drains.values():
            drain.connect(60)
        # --queue: nothing dropped at the player when a pipeline falls behind on a loaded
        # machine (the default 100 lost observations to the slower pipeline).
        # --wait-for-subscribers: the first message goes out once each topic has its pipeline
        # connected, not after rosbag play's fixed 0.2 s advertise delay (a loaded CI run once
        # delivered fewer than the bag's observations to /wrong: the first ones went out before
        # its manager had connected to the new publisher).
        play = subprocess.Popen(["rosbag", "play", "-q", "-k", "--clock", "--queue=100000",
                                 "--wait-for-subscribers",
                                 in_bag, "__name:=playback_bench_player"], stdout=subprocess.DEVNULL,
                                start_new_session=True)
        try:
            # Halfway through the bag (simulated time), move the hitting plane.
            half = 100.0 + 0.5 * (t_end - 100.0)
            deadline = time.time() + 60
            while time.time() < deadline:
                with lock:
                    if preds and preds[-1][0] > half:
                        break
                time.sleep(0.01)
            with lock:
                t_change = preds[-1][0] if preds else float("inf")
            client.update_configuration({"hit_plane_value": NEW_PLANE})
            # The player (kept alive) has delivered the whole bag to both pipelines.
            for ns, manager in managers.items():
                try:
                    sync.wait_until(lambda: sync.received(manager, ns + "/observation") >= n_obs,
                                    120, "%s received the bag's %d observations" % (manager, n_obs))
                except AssertionError as e:
                    raise AssertionError("%s (it has %d; the player sent it %d)" % (
                        e, sync.received(manager, ns + "/observation"),
                        sync.sent_to(ns + "/observation", manager)))
        finally:
            os.killpg(play.pid, signal.SIGINT)
            play.wait(timeout=30)
            try:
                # Both pipelines processed every observation; the recorder has every prediction.
                for ns, drain in drains.items():
                    drain.drain()
                    sync.wait_received_all(ns + "/prediction", recorder)
                sync.wait_received_all("/topspin/prediction", rospy.get_name(),
                                       have=lambda: len(preds))
            finally:
                os.killpg(rec.pid, signal.SIGINT)
                rec.wait(timeout=30)
        sync.wait_until(lambda: os.path.exists(out_bag), 30, "rosbag record closed the bag")

        with lock:
            got = list(preds)
        self.assertLess(t_change, t_end, "no prediction reached the middle of the bag")
        # The change is an event in the prediction stream itself: the first prediction with the
        # new plane. Every prediction before it has the old plane, every one after it the new
        # one (no mixing), and it comes soon after the change was requested (bag time).
        first_new = next((i for i, p in enumerate(got) if abs(p[1] - NEW_PLANE) < 1e-6), None)
        self.assertIsNotNone(first_new, "no prediction with the new plane")
        before, after = got[:first_new], got[first_new:]
        self.assertGreater(len([p for p in before if p[0] <= t_change]), 30)
        self.assertGreater(len(after), 30)
        self.assertLess(after[0][0] - t_change, 0.5,
                        "the new plane took more than 0.5 s of bag time to reach the predictions")
        for p in before:
            self.assertAlmostEqual(p[1], -1.37, places=6)
        for p in after:
            self.assertAlmostEqual(p[1], NEW_PLANE, places=6, msg="a prediction after the change "
                                   "still has the old plane")
        hits_after = [p[3] for p in after if p[2]]
        self.assertGreater(len(hits_after), 10)
        for x in hits_after:
            self.assertAlmostEqual(x, NEW_PLANE, delta=1e-3)

        scores = {}
        for topic in ("/topspin/prediction", "/wrong/prediction"):
            j = os.path.join(d, topic.strip("/").replace("/", "_") + ".json")
            r = bench(out_bag, topic, j)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("horizon [s]", r.stdout)
            scores[topic] = json.load(open(j))
        good, bad = scores["/topspin/prediction"], scores["/wrong/prediction"]
        rospy.loginfo("bench playback: matched %s", json.dumps(good))
        rospy.loginfo("bench playback: wrong %s", json.dumps(bad))
        self.assertGreaterEqual(good["flights"], 5)
        self.assertGreater(good["scored"], 100)
        for b in good["bins"]:
            med = b["position_error_m"]["median"]
            self.assertIsNotNone(med, "empty bin %s" % b)
            self.assertLess(med, 0.05, "matched model error too large in bin %s" % b)
        self.assertLess(good["bins"][1]["position_error_m"]["median"], 0.015)
        self.assertIsNotNone(good["bounce_error_m"]["median"])
        self.assertLess(good["bounce_error_m"]["median"], 0.025)
        # The wrong model's arcs drift away further ahead (measured here: 1.5x at 0.2-0.3 s,
        # 1.8x at 0.3-0.4 s).
        self.assertGreater(bad["bins"][4]["position_error_m"]["median"],
                           1.25 * good["bins"][4]["position_error_m"]["median"])
        self.assertGreater(bad["bins"][5]["position_error_m"]["median"],
                           1.4 * good["bins"][5]["position_error_m"]["median"])

        r = bench(out_bag, "/nope", os.path.join(d, "x.json"))
        self.assertEqual(r.returncode, 2)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn("no topic /nope", r.stderr)


if __name__ == "__main__":
    rostest.rosrun("topspin", "playback_bench", PlaybackBench, sys.argv)
