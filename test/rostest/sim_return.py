#!/usr/bin/python3
"""rostest node: topspin/BallSimulator executes racket commands (issue 21). The test drives
/clock; for each shot that reaches the hitting plane it plans the return from the shot's TRUE
hitting state (/topspin/plan_return) and sends the command to the simulator, the second such
shot's with the face normal turned by a drawn angle (seeded). The simulator's landing
(sim/return_landing) of the right command is on the target, that of the turned one is not: the
simulator flies the command it was given, not the plan's expectation.

Counted, not timed (docs/design/testing.md): each clock tick goes out once the simulator has the
previous one, a command once the simulator has it before the clock moves on."""
import math
import os
import random
import sys
import threading
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock
from topspin.msg import RacketCommand, ReturnLanding, ShotTruth
from topspin.srv import PlanReturn, PlanReturnRequest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import topspin_sync as sync  # noqa: E402

SIM = "/topspin/ball_simulator"
SHOTS = 4  # sim_return.test


class SimReturn(unittest.TestCase):
    def test_simulator_executes_the_command(self):
        rospy.init_node("sim_return_test")
        me = rospy.get_name()
        lock = threading.Lock()
        truths, landings = [], []

        def on_truth(m):
            with lock:
                truths.append(m)

        def on_landing(m):
            with lock:
                landings.append(m)

        rospy.Subscriber("/topspin/sim/truth", ShotTruth, on_truth, queue_size=50)
        rospy.Subscriber("/topspin/sim/return_landing", ReturnLanding, on_landing, queue_size=50)
        clock = rospy.Publisher("/clock", Clock, queue_size=10)
        commands = rospy.Publisher("/topspin/racket_command", RacketCommand, queue_size=10)
        rospy.wait_for_service("/topspin/plan_return", timeout=60)
        plan = rospy.ServiceProxy("/topspin/plan_return", PlanReturn)
        sync.wait_for_connection("/clock", SIM, 60, from_node=me)
        sync.wait_for_connection("/topspin/racket_command", SIM, 60, from_node=me)
        sync.wait_for_connection("/topspin/sim/truth", me, 60)
        sync.wait_for_connection("/topspin/sim/return_landing", me, 60)

        rng = random.Random(2107)
        turn = math.radians(rng.uniform(3.0, 6.0)) * rng.choice((-1, 1))
        t, dt, k, sent, seen = 100.0, 0.02, 0, 0, 0
        planned = {}  # shot index -> (target, turned)
        while True:
            with lock:
                done = len(truths) == SHOTS and len(landings) == sum(m.has_hit for m in truths)
                new = truths[seen:]
            if done:
                break
            self.assertLess(t, 160.0, "the simulated shots did not end")
            for m in new:
                seen += 1
                if not m.has_hit:
                    continue
                req = PlanReturnRequest()
                req.ball = m.hit
                req.ball.covariance = [1e-6 if i % 10 == 0 else 0.0 for i in range(81)]
                target = (0.8, 0.25 if len(planned) % 2 else -0.25)
                req.target.x, req.target.y = target
                req.net_clearance = 0.05
                res = plan(req)
                self.assertTrue(res.success, res.message)
                c = res.command
                c.header.stamp = m.hit.header.stamp - rospy.Duration(0.3)  # >= ~return_lead
                c.hit_time = m.hit.header.stamp
                turned = len(planned) == 1
                if turned:  # the face normal turned about the vertical
                    x, y = c.racket_normal.x, c.racket_normal.y
                    c.racket_normal.x = math.cos(turn) * x - math.sin(turn) * y
                    c.racket_normal.y = math.sin(turn) * x + math.cos(turn) * y
                planned[m.shot_index] = (target, turned)
                commands.publish(c)
                sent += 1
                sync.wait_until(lambda: sync.received(SIM, "/topspin/racket_command") >= sent, 30,
                                "the simulator has command %d" % sent)
            c = Clock()
            c.clock = rospy.Time.from_sec(t)
            clock.publish(c)
            k += 1
            t += dt
            sync.wait_until(lambda: sync.received(SIM, "/clock") >= k, 30,
                            "the simulator has clock tick %d" % k, poll=0.002)
        with lock:
            got = {m.shot_index: m for m in landings}
        self.assertGreaterEqual(len(planned), 2, "fewer than two shots reached the hitting plane")
        for index, (target, turned) in planned.items():
            m = got[index]
            self.assertTrue(m.commanded, "shot %d: the simulator did not use the command" % index)
            self.assertTrue(m.feasible)
            self.assertAlmostEqual((m.header.stamp - m.command_stamp).to_sec(), 0.3, delta=1e-5)
            miss = math.hypot(m.landing.x - target[0], m.landing.y - target[1])
            rospy.loginfo("shot %d (%s): landing (%.3f, %.3f), %.1f mm from the target", index,
                          "turned %.1f deg" % math.degrees(turn) if turned else "as planned",
                          m.landing.x, m.landing.y, miss * 1e3)
            if turned:
                self.assertTrue(not m.landed or miss > 0.05,
                                "shot %d: the turned face landed on the target" % index)
            else:
                self.assertTrue(m.landed, "shot %d: the planned return did not land" % index)
                self.assertLess(miss, 0.01, "shot %d" % index)


if __name__ == "__main__":
    rostest.rosrun("topspin", "sim_return", SimReturn, sys.argv)
