#!/usr/bin/env python3
"""Where the demo's tracking maximum and spin NEES come from (docs/results/demo_tail.md).

usage: demo_tail_breakdown.py RUN.bag [N]
The bag records /topspin/pantilt_left/tracking, /topspin/pantilt_right/tracking,
/topspin/sim/truth, /topspin/sim/true_state and /topspin/spin during ./scripts/demo.
Prints the N largest tracking errors over the locked frames (the DemoScorer's lock rule: a
servo frame at <= 10 px starts the lock, a lost frame or 0.1 s without servo ends it), each
with the shot phase (time to the bounce) and the head's errors of the frames around it, and
the spin NEES split into rate (along the estimated axis, 1 dof) and axis (2 dof) per method
(brand / trajectory fallback) before and after the bounce.
"""
import bisect
import sys

import numpy as np
import rosbag
from topspin.msg import BallSpin, TrackingStatus


def main():
    bag = rosbag.Bag(sys.argv[1])
    top = int(sys.argv[2]) if len(sys.argv) > 2 else 12
    shots = [(m.header.stamp.to_sec(), m.bounce.header.stamp.to_sec() if m.has_bounce else None)
             for _, m, _ in bag.read_messages(topics=['/topspin/sim/truth'])]
    bounces = [b for _, b in shots if b is not None]
    # Tracking: the scorer's lock rule.
    found = []
    for head in ('left', 'right'):
        seq = [(m.header.stamp.to_sec(), m.mode, m.error_px, m.at_joint_limit) for _, m, _ in
               bag.read_messages(topics=['/topspin/pantilt_%s/tracking' % head])]
        locked, last = False, -1e9
        for i, (t, mode, e, lim) in enumerate(seq):
            if mode != TrackingStatus.MODE_SERVO:
                if mode == TrackingStatus.MODE_LOST or t - last > 0.1:
                    locked = False
                continue
            if t - last > 0.1:
                locked = False
            last = t
            lock_on = not locked and e <= 10.0
            if e <= 10.0:
                locked = True
            if locked and not lim:
                found.append((e, head, t, lock_on, seq, i))
    found.sort(key=lambda r: -r[0])
    print('tracking: %d locked frames; largest:' % len(found))
    for e, head, t, lock_on, seq, i in found[:top]:
        near = [b for b in bounces if abs(t - b) < 0.6]
        to_b = min(near, key=lambda b: abs(t - b)) if near else None
        ctx = ' '.join('%.1f' % s[2] if s[1] == TrackingStatus.MODE_SERVO else '-'
                       for s in seq[max(0, i - 4):i + 4])
        print('  %6.2f px %-5s t %.4f %s%s | frames around: %s' % (
            e, head, t, 'lock-on frame ' if lock_on else '',
            'bounce %+.4f s' % (t - to_b) if to_b is not None else '', ctx))
    after = [r[0] for r in found if not r[3]]
    print('  max over the frames after the lock-on frame: %.2f px' % max(after))
    # Spin NEES by class.
    ts, ws = [], []
    for _, m, _ in bag.read_messages(topics=['/topspin/sim/true_state']):
        ts.append(m.header.stamp.to_sec())
        ws.append(np.array([m.spin.x, m.spin.y, m.spin.z]))

    def true_at(t):  # as eval::PredictionScorer::trueSpinAt
        i = bisect.bisect_left(ts, t)
        if i >= len(ts):
            return None
        if ts[i] == t:
            return ws[i]
        if i == 0:
            return None
        w0, w1 = ws[i - 1], ws[i]
        if np.linalg.norm(w1 - w0) > 0.02 * max(np.linalg.norm(w0), np.linalg.norm(w1)) + 1:
            return None
        u = (t - ts[i - 1]) / (ts[i] - ts[i - 1])
        return (1 - u) * w0 + u * w1

    rows = []
    for _, m, _ in bag.read_messages(topics=['/topspin/spin']):
        t = m.header.stamp.to_sec()
        wt = true_at(t)
        if wt is None:
            continue
        w = np.array([m.spin.x, m.spin.y, m.spin.z])
        C = np.array(m.spin_covariance).reshape(3, 3)
        C = 0.5 * (C + C.T)
        if np.min(np.linalg.eigvalsh(C)) <= 0:
            continue
        d = w - wt
        a = w / np.linalg.norm(w) if np.linalg.norm(w) > 1e-9 else np.array([1.0, 0, 0])
        U = np.linalg.svd(np.eye(3) - np.outer(a, a))[0][:, :2]
        rate = (d @ a) ** 2 / (a @ C @ a)
        axis = (U.T @ d) @ np.linalg.solve(U.T @ C @ U, U.T @ d)
        after = any(b < t < b + 0.5 for b in bounces)
        rows.append((m.method, after, d @ np.linalg.solve(C, d), rate, axis))
    R = np.array([r[2:] for r in rows])
    print('spin NEES: %d messages, mean %.2f (median %.2f); rate mean %.2f (1 dof), axis mean %.2f (2 dof)'
          % (len(R), R[:, 0].mean(), np.median(R[:, 0]), R[:, 1].mean(), R[:, 2].mean()))
    names = {BallSpin.METHOD_BRAND: 'brand', BallSpin.METHOD_TRAJECTORY: 'trajectory fallback'}
    for method in sorted(set(r[0] for r in rows)):
        for after in (False, True):
            X = np.array([r[2:] for r in rows if r[0] == method and r[1] == after])
            if len(X) == 0:
                continue
            print('  %-20s %-17s %5d messages: NEES mean %6.2f median %5.2f >16: %3d | rate mean %5.2f median %5.2f | axis mean %5.2f median %5.2f'
                  % (names.get(method, str(method)), 'after the bounce' if after else 'before the bounce',
                     len(X), X[:, 0].mean(), np.median(X[:, 0]), (X[:, 0] > 16).sum(),
                     X[:, 1].mean(), np.median(X[:, 1]), X[:, 2].mean(), np.median(X[:, 2])))


if __name__ == '__main__':
    main()
