#!/usr/bin/python3
"""rostest node (issue 8): a bag of simulated observations (`topspin simulate`, default world)
is played with --clock into two pipelines on /use_sim_time: /topspin with the world's model and
/wrong with zhang2014. Between the bag's two halves (two bags played one after the other, the
pipelines running throughout), dynamic_reconfigure moves /topspin's hitting plane: every
prediction of the second half carries the new plane and hits it there, every one of the first
half the old.
The run is recorded, and `topspin bench playback` scores each pipeline's recorded predictions
against the later observations in that bag: finite, small for the matched model, larger for the
wrong one; a missing topic is a one-line error.

Synchronised (docs/design/testing.md): the recorder is connected to both pipelines' predictions
before the bag plays; each player waits for the pipelines' subscriptions and stays alive (-k)
until both pipelines have received every observation of its half; the plane moves once both
pipelines answered a sentinel behind the first half (every one of its predictions is out), so
the change falls between two known stamps whatever the machine's load (it used to be requested
when this node saw a prediction past the middle, which a loaded run once saw after the last);
the bag is closed once both pipelines answered a sentinel behind the second half and the
recorder has every prediction they sent."""
import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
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


def make_input_bag(paths, csv_path):
    """Observations of every simulated shot, shots 0.5 s apart, on both pipelines' topics; the
    first half of the shots into paths[0], the rest into paths[1]. Returns the observations in
    each, the first stamp of the second and the end [s]."""
    rows = list(csv.DictReader(open(csv_path)))
    shots = {}
    for r in rows:
        shots.setdefault(r["trajectory"], []).append(r)
    shots = list(shots.values())
    half = len(shots) // 2
    t_next = 100.0
    counts, t_half = [0, 0], None
    for part, (path, group) in enumerate(zip(paths, (shots[:half], shots[half:]))):
        with rosbag.Bag(path, "w") as bag:
            for rs in group:
                t0 = float(rs[0]["t"])
                for r in rs:
                    m = BallObservation()
                    stamp = rospy.Time.from_sec(t_next + float(r["t"]) - t0)
                    if part == 1 and t_half is None:
                        t_half = stamp.to_sec()
                    m.header.stamp = stamp
                    m.header.frame_id = "table"
                    m.position.x, m.position.y, m.position.z = (float(r[k]) for k in "xyz")
                    m.position_covariance = [4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 4e-6]
                    m.source = "bag"
                    bag.write("/topspin/observation", m, stamp)
                    bag.write("/wrong/observation", m, stamp)
                    counts[part] += 1
                t_next = stamp.to_sec() + 0.5
    return counts, t_half, t_next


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
        sim_csv, out_bag = (os.path.join(d, f) for f in ("sim.csv", "run.bag"))
        subprocess.run([tool(), "simulate", "--out", sim_csv, "--shots", "6", "--seed", "5",
                        "--speed-min", "5", "--speed-max", "8", "--serve-fraction", "0",
                        "--spin-max", "200"], check=True, timeout=60, stdout=subprocess.DEVNULL)
        halves = [os.path.join(d, "in_%d.bag" % i) for i in (1, 2)]
        (n1, n2), t_change, t_end = make_input_bag(halves, sim_csv)
        self.assertGreater(min(n1, n2), 100)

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
        def play(bag_path, n):
            """Plays one half with its clock until both pipelines have its n observations.
            --queue: nothing dropped at the player when a pipeline falls behind on a loaded
            machine (the default 100 lost observations to the slower pipeline).
            --wait-for-subscribers: the first message goes out once each topic has its
            pipeline connected, not after rosbag play's fixed 0.2 s advertise delay (a loaded CI
            run once delivered fewer than the bag's observations to /wrong)."""
            player = subprocess.Popen(["rosbag", "play", "-q", "-k", "--clock", "--queue=100000",
                                       "--wait-for-subscribers", bag_path,
                                       "__name:=playback_bench_player"],
                                      stdout=subprocess.DEVNULL, start_new_session=True)
            try:
                for ns, manager in managers.items():
                    try:
                        sync.wait_until(lambda: sync.received(manager, ns + "/observation") >= n,
                                        120, "%s received the %d observations of %s"
                                        % (manager, n, os.path.basename(bag_path)))
                    except AssertionError as e:
                        raise AssertionError("%s (it has %d; the player sent it %d)" % (
                            e, sync.received(manager, ns + "/observation"),
                            sync.sent_to(ns + "/observation", manager)))
            finally:
                os.killpg(player.pid, signal.SIGINT)
                player.wait(timeout=30)

        try:
            play(halves[0], n1)
            # Every observation of the first half processed and its predictions here: the
            # plane moves between the two halves.
            for drain in drains.values():
                drain.drain()
            sync.wait_received_all("/topspin/prediction", rospy.get_name(), have=lambda: len(preds))
            client.update_configuration({"hit_plane_value": NEW_PLANE})
            self.assertAlmostEqual(client.get_configuration(timeout=10)["hit_plane_value"],
                                   NEW_PLANE)
            play(halves[1], n2)
        finally:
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
        # The change falls between the halves: every prediction of the first half has the old
        # plane, every one of the second the new one (no mixing, no delay).
        before = [p for p in got if p[0] < t_change - 1e-6]
        after = [p for p in got if p[0] >= t_change - 1e-6]
        self.assertGreater(len(before), 30)
        self.assertGreater(len(after), 30)
        self.assertLess(after[-1][0], t_end)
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
