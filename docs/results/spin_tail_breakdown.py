#!/usr/bin/python3
"""The spin tail breakdown of docs/results/spin_tail.md from a bag of a brand demo.

Record (a rosmaster of your own, then the demo on it):
  rosbag record -O run.bag /topspin/spin /topspin/sim/true_state /topspin/sim/truth \
      /topspin/prediction /topspin/trajectory_spin/state /topspin/brand &
  TOPSPIN_DEMO_OWN_MASTER=0 ./scripts/demo --brand --shots 10 --seed S
then: /usr/bin/python3 docs/results/spin_tail_breakdown.py run.bag
Per shot: the decision prediction (last >= 0.1 s before the true bounce) and which spin it
carried; per BallSpin: error and NEES by class; per shot: the brand readings (latitude about
the true axis, i.e. near-axis tracks) and the trajectory prior's error and NEES."""
import sys, math, bisect
import numpy as np
import rosbag

def vec(v): return np.array([v.x, v.y, v.z])

def load(path):
    shots, true_t, true_w, spins, preds = [], [], [], [], []
    with rosbag.Bag(path) as b:
        for topic, m, _ in b.read_messages():
            if topic == '/topspin/sim/truth':
                shots.append(dict(t0=m.header.stamp.to_sec(), tb=m.bounce.header.stamp.to_sec() if m.has_bounce else None,
                                  w0=vec(m.initial.spin), wb=vec(m.bounce.spin) if m.has_bounce else None, end=m.end.to_sec()))
            elif topic == '/topspin/sim/true_state':
                true_t.append(m.header.stamp.to_sec()); true_w.append(vec(m.spin))
            elif topic == '/topspin/spin':
                spins.append(dict(t=m.header.stamp.to_sec(), w=vec(m.spin), C=np.array(m.spin_covariance).reshape(3, 3),
                                  method=m.method, conf=m.confidence, tid=m.trajectory_id))
            elif topic == '/topspin/prediction':
                preds.append(dict(t=m.header.stamp.to_sec(), w=vec(m.start.spin), valid=m.start.spin_valid, tid=m.trajectory_id))
    o = np.argsort(true_t)
    return shots, np.array(true_t)[o], np.array(true_w)[o], spins, preds

def truth_at(true_t, true_w, t):
    i = bisect.bisect_left(true_t, t)
    best = None
    for j in (i - 1, i):
        if 0 <= j < len(true_t) and (best is None or abs(true_t[j] - t) < abs(true_t[best] - t)): best = j
    if best is None or abs(true_t[best] - t) > 0.02: return None
    return true_w[best]

def errs(w, wt):
    r = np.linalg.norm(wt)
    rate = 100 * abs(np.linalg.norm(w) - r) / r if r > 1e-6 else float('nan')
    ax = math.degrees(math.acos(np.clip(np.dot(w, wt) / (np.linalg.norm(w) * r), -1, 1))) if r > 1e-6 and np.linalg.norm(w) > 1e-6 else float('nan')
    return rate, ax

def main():
    shots, true_t, true_w, spins, preds = load(sys.argv[1])
    lead = 0.1
    print('per shot (decision = last prediction >= %.2f s before the true bounce):' % lead)
    print('shot  |w0|   t_dec-t0  rate%%   axis   method_of_last_spin  spin_age  conf  frames_since_launch')
    rates, axes = [], []
    for k, s in enumerate(shots):
        if s['tb'] is None: continue
        dec = [p for p in preds if s['t0'] <= p['t'] <= s['tb'] - lead]
        if not dec: print(k, 'no decision'); continue
        d = dec[-1]
        r, a = errs(d['w'], s['w0'])
        last = [x for x in spins if s['t0'] <= x['t'] <= d['t']]
        ls = last[-1] if last else None
        nb = sum(1 for x in last if x['method'] == 0)
        print('%2d %6.0f %8.3f %7.1f %6.1f  %s age %.3f conf %.2f  brand msgs %d of %d  valid %s' % (
            k, np.linalg.norm(s['w0']), d['t'] - s['t0'], r, a,
            ('BRAND' if ls and ls['method'] == 0 else 'TRAJ' if ls else 'none'),
            d['t'] - ls['t'] if ls else -1, ls['conf'] if ls else -1, nb, len(last), d['valid']))
        rates.append(r)
        if np.linalg.norm(s['w0']) >= 50: axes.append(a)
    print('rate median %.2f p90 %.2f ; axis median %.2f p90 %.2f' % (np.median(rates), np.quantile(rates, .9), np.median(axes), np.quantile(axes, .9)))
    # Per BallSpin
    print('\nper BallSpin: class counts, error and NEES')
    rows = []
    for x in spins:
        wt = truth_at(true_t, true_w, x['t'])
        if wt is None: continue
        sh = [s for s in shots if s['t0'] - 0.01 <= x['t'] <= s['end'] + 0.01]
        s = sh[-1] if sh else None
        after = s is not None and s['tb'] is not None and x['t'] > s['tb']
        e = x['w'] - wt
        try: nees = float(e @ np.linalg.solve(x['C'], e))
        except np.linalg.LinAlgError: nees = float('inf')
        r, a = errs(x['w'], wt)
        rows.append(dict(method=x['method'], after=after, dt=x['t'] - (s['t0'] if s else x['t']), rate=r, axis=a, nees=nees,
                         wt=np.linalg.norm(wt), sig=math.sqrt(max(np.trace(x['C']), 0))))
    def summ(name, rr):
        rr = [q for q in rr if np.isfinite(q["rate"])]
        if not rr: print('%-34s n=0' % name); return
        ne = np.array([q['nees'] for q in rr]); ra = np.array([q['rate'] for q in rr]); ax = np.array([q['axis'] for q in rr if q['wt'] >= 50])
        print('%-34s n=%4d rate med %6.1f p90 %6.1f | axis med %5.1f p90 %5.1f | NEES mean %8.2f med %6.2f | >16: %d' % (
            name, len(rr), np.median(ra), np.quantile(ra, .9), np.median(ax) if len(ax) else -1, np.quantile(ax, .9) if len(ax) else -1,
            ne.mean(), np.median(ne), int((ne > 16).sum())))
    summ('all', rows)
    summ('brand', [q for q in rows if q['method'] == 0])
    summ('trajectory fallback', [q for q in rows if q['method'] != 0])
    summ('brand, before bounce', [q for q in rows if q['method'] == 0 and not q['after']])
    summ('brand, after bounce', [q for q in rows if q['method'] == 0 and q['after']])
    summ('brand, first 0.1 s', [q for q in rows if q['method'] == 0 and q['dt'] < 0.1 and not q['after']])
    summ('brand, > 0.1 s before bounce', [q for q in rows if q['method'] == 0 and q['dt'] >= 0.1 and not q['after']])
    summ('fallback, before bounce', [q for q in rows if q['method'] != 0 and not q['after']])
    summ('fallback, after bounce', [q for q in rows if q['method'] != 0 and q['after']])
    alias = [q for q in rows if q['method'] == 0 and q['axis'] < 20 and q['rate'] > 20]
    flip = [q for q in rows if q['axis'] > 150]
    summ('brand alias (axis ok, rate > 20%)', alias)
    summ('sign flip (axis > 150 deg)', flip)



def readings(path):
    """The brand readings and the trajectory prior per shot."""
    shots, br, prior = [], [], []
    with rosbag.Bag(path) as b:
        for topic, m, _ in b.read_messages(topics=['/topspin/sim/truth', '/topspin/brand', '/topspin/trajectory_spin/state']):
            if topic == '/topspin/sim/truth':
                shots.append(dict(t0=m.header.stamp.to_sec(), tb=m.bounce.header.stamp.to_sec(), w=vec(m.initial.spin), wb=vec(m.bounce.spin)))
            elif topic == '/topspin/brand':
                br.append((m.header.stamp.to_sec(), m.header.frame_id, vec(m.direction), m.confidence))
            else:
                prior.append((m.header.stamp.to_sec(), vec(m.spin), np.array(m.covariance).reshape(9, 9)[6:, 6:]))
    for k, s in enumerate(shots):
        a = s['w'] / np.linalg.norm(s['w'])
        rs = [x for x in br if s['t0'] <= x[0] < s['tb']]
        lat = np.array([x[2] @ a for x in rs])
        cams = {}
        for x in rs: cams[x[1]] = cams.get(x[1], 0) + 1
        ps = [x for x in prior if s['t0'] <= x[0] < s['tb'] - 0.1]
        pe = ''
        if ps:
            p = ps[-1]; e = p[1] - s['w']
            pe = 'prior err %.0f rad/s sig %s nees %.1f' % (np.linalg.norm(e), np.sqrt(np.diag(p[2])).round(0), e @ np.linalg.solve(p[2], e))
        print('shot %d |w| %.0f w %s readings %d %s  cos(lat) mean %.2f std %.3f conf %.2f | %s' % (k, np.linalg.norm(s['w']), s['w'].round(0), len(rs), cams,
              lat.mean() if len(lat) else np.nan, lat.std() if len(lat) else np.nan, np.mean([x[3] for x in rs]) if rs else np.nan, pe))


if __name__ == '__main__':
    main()
    print('\nper shot: brand readings before the bounce and the trajectory prior at the decision')
    readings(sys.argv[1])
