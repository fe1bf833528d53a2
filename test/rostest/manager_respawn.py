#!/usr/bin/python3
"""rostest node: respawn of the robot's nodelet manager and its loaders (issue 20 item 7,
issue 17). The loaders run without a bond; scripts/loader_guard (their launch prefix) does the
bond's jobs.

0. A loader killed with SIGKILL: the guard unloads its nodelet from the manager and roslaunch
   respawns the loader, which loads it again; the new loader stays (a loader whose name is
   still loaded would fail and be respawned over and over), and shots are predicted.
1. robot.launch (respawn on by default): a shot is predicted; the manager is killed with
   SIGKILL as soon as its nodelets are loaded, i.e. within its first heartbeat period after the
   load, where a bond would never notice (bondcpp starts the loader's heartbeat timeout only
   at the sister's second heartbeat: the loader stayed bonded to the dead manager forever, 2/2
   runs before the guard). The guard ends a loader whose manager is a new process, so roslaunch
   respawns it; a new manager process registers, the nodelets are reloaded (TrajectoryPrediction
   subscribes to the observations again) and a shot is predicted again, within 20 s of the kill.
2. robot.launch respawn:=false, started here under its own master: the manager is `required`,
   so killing it ends that roslaunch, which names the dead process.
Every wait is on an event (a new pid, a registration, a connection, a prediction stamp, the
process exit) with a bound that only fails the test."""
import os
import random
import signal
import subprocess
import sys
import threading
import time
import unittest
import xmlrpc.client

import rosgraph
import rospy
import rostest
from topspin.msg import BallObservation, PredictedTrajectory

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import topspin_sync as sync  # noqa: E402

# ---- local sync helpers (to be folded into test/rostest/topspin_sync.py by the lead) ----


def wait_until(predicate, timeout, step=0.05):
    """True as soon as predicate() holds; False after `timeout` s (a failure bound only)."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        if predicate():
            return True
        time.sleep(step)
    return bool(predicate())


def node_pid(master, name):
    """The pid of node `name` registered at `master` (rosgraph.Master), or None."""
    try:
        uri = master.lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/manager_respawn_test")
        return pid if code == 1 else None
    except Exception:  # not registered (yet), or its process is gone
        return None


def subscribers(master, topic):
    """Node names the master lists as subscribers of `topic`."""
    try:
        for t, nodes in master.getSystemState()[1]:
            if t == topic:
                return set(nodes)
    except Exception:
        pass
    return set()

# ---- end of local sync helpers ----

MANAGER = "/topspin/topspin_manager"


class ManagerRespawn(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("manager_respawn_test")
        cls.master = rosgraph.Master("/manager_respawn_test")
        cls.lock = threading.Lock()
        cls.preds = []
        cls.rng = random.Random(7)
        cls.sub = rospy.Subscriber("/topspin/prediction", PredictedTrajectory, cls.on_pred,
                                   queue_size=1000)
        cls.pub = rospy.Publisher("/topspin/observation", BallObservation, queue_size=1000)

    @classmethod
    def on_pred(cls, m):
        with cls.lock:
            cls.preds.append(m)

    def shot(self, n=25, dt=1.0 / 150):
        t0 = rospy.Time.now().to_sec()
        for k in range(n):
            t = k * dt
            m = BallObservation()
            m.header.stamp = rospy.Time.from_sec(t0 + t)
            m.header.frame_id = "table"
            g = lambda: self.rng.gauss(0.0, 0.002)
            m.position.x = 1.2 - 5.0 * t + g()
            m.position.y = 0.05 + g()
            m.position.z = 0.3 + 0.8 * t - 4.9 * t * t + g()
            m.position_covariance = [4e-6, 0, 0, 0, 4e-6, 0, 0, 0, 4e-6]
            m.source = "test"
            self.pub.publish(m)
            time.sleep(0.003)
        return t0, t0 + (n - 1) * dt

    def predicted(self, span, timeout=10.0):
        lo, hi = span

        def seen():
            with self.lock:
                return any(lo - 1e-6 <= p.header.stamp.to_sec() <= hi + 1e-6 for p in self.preds)
        return wait_until(seen, timeout)

    def resume(self, timeout=60.0):
        """Shots until one is predicted (the number of shots), or 0 after `timeout` s. A
        reloaded nodelet subscribes anew and its connections come up a moment after the load:
        each shot is a new event to predict, and the first shot after that must be predicted."""
        deadline = time.time() + timeout
        connected = lambda: (self.pub.get_num_connections() > 0 and
                             self.sub.get_num_connections() > 0)
        shots = 0
        while wait_until(connected, max(0.0, deadline - time.time())):
            if time.time() >= deadline:
                break
            shots += 1
            if self.predicted(self.shot(), timeout=3.0):
                return shots
        return 0

    def test_0_a_killed_loader_is_unloaded_and_loaded_again(self):
        loader = "/topspin/trajectory_prediction"
        self.assertTrue(wait_until(lambda: self.pub.get_num_connections() > 0, 30.0))
        self.assertTrue(wait_until(lambda: self.sub.get_num_connections() > 0, 30.0))
        self.assertTrue(self.predicted(self.shot()), "no prediction before the kill")
        pid = node_pid(self.master, loader)
        self.assertIsNotNone(pid, "loader %s not found" % loader)
        os.kill(pid, signal.SIGKILL)
        self.assertTrue(wait_until(lambda: node_pid(self.master, loader) not in (None, pid),
                                   60.0), "no new loader process after SIGKILL")
        sync.wait_for_nodelets([loader], MANAGER, 60.0)
        new_pid = node_pid(self.master, loader)
        self.assertTrue(self.resume(), "no prediction after the loader's respawn")
        for k in range(3):
            self.assertTrue(self.predicted(self.shot()), "shot %d after the loader's respawn" % k)
        self.assertEqual(node_pid(self.master, loader), new_pid,
                         "the respawned loader did not stay (its nodelet was still loaded?)")

    def test_1_predictions_resume_after_sigkill(self):
        self.assertTrue(wait_until(lambda: self.pub.get_num_connections() > 0, 30.0))
        self.assertTrue(wait_until(lambda: self.sub.get_num_connections() > 0, 30.0))
        self.assertTrue(self.predicted(self.shot()), "no prediction before the kill")
        # The nodelets are loaded: the kill falls right after the load, in the window where a
        # bond alone never noticed it (see the module docstring).
        sync.wait_for_nodelets(["/topspin/trajectory_prediction", "/topspin/rebound_model"],
                               MANAGER, 30.0)
        pid = node_pid(self.master, MANAGER)
        self.assertIsNotNone(pid, "manager not found")
        killed = time.time()
        os.kill(pid, signal.SIGKILL)
        # Events: a new manager process registers; TrajectoryPrediction (in it) subscribes to
        # the observations again; our publisher and subscriber are connected to it.
        self.assertTrue(wait_until(lambda: node_pid(self.master, MANAGER) not in (None, pid), 60.0),
                        "no new manager process after SIGKILL (respawn off?)")
        self.assertTrue(wait_until(lambda: MANAGER in subscribers(self.master,
                                                                  "/topspin/observation"), 60.0))
        shots = self.resume()
        self.assertTrue(shots, "predictions did not resume after the manager was killed")
        self.assertLess(time.time() - killed, 20.0, "predictions resumed only %.1f s after the "
                        "kill" % (time.time() - killed))
        rospy.loginfo("manager_respawn: predictions resumed %.1f s after SIGKILL (%d shots)",
                      time.time() - killed, shots)
        # And they keep coming.
        for k in range(3):
            self.assertTrue(self.predicted(self.shot()), "shot %d after the respawn" % k)

    def test_2_without_respawn_the_manager_is_required(self):
        port = random.Random(os.getpid()).randint(20000, 29999)
        env = dict(os.environ)
        env["ROS_MASTER_URI"] = "http://localhost:%d" % port
        proc = subprocess.Popen(
            ["roslaunch", "-p", str(port), "topspin", "robot.launch", "respawn:=false"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        out = []
        reader = threading.Thread(target=lambda: out.extend(proc.stdout), daemon=True)
        reader.start()
        try:
            master = rosgraph.Master("/manager_respawn_test", master_uri=env["ROS_MASTER_URI"])
            self.assertTrue(wait_until(lambda: MANAGER in subscribers(master,
                                                                      "/topspin/observation"),
                                       60.0), "the respawn:=false pipeline did not start")
            pid = node_pid(master, MANAGER)
            self.assertIsNotNone(pid)
            os.kill(pid, signal.SIGKILL)
            self.assertTrue(wait_until(lambda: proc.poll() is not None, 60.0),
                            "roslaunch went on after its required manager died")
        finally:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                try:
                    proc.wait(30)
                except subprocess.TimeoutExpired:
                    proc.kill()
        reader.join(10)
        text = "".join(out)
        self.assertIn("REQUIRED process", text, text[-2000:])
        self.assertIn("topspin_manager", text[text.find("REQUIRED process"):][:200])


if __name__ == "__main__":
    rostest.rosrun("topspin", "manager_respawn", ManagerRespawn, sys.argv)
