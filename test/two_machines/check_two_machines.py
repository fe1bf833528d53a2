#!/usr/bin/python3
"""Suite test (issue 19): a short run of the pipeline on two machines (scripts/two_machines
--fast: two network namespaces joined by a veth pair, the camera side and the control side each
with its own ROS_IP, one master; positions, the whole system is too slow for the suite) over a
link with 1 ms delay and 1 % seeded loss, taken down for 1 s in the middle of flight 3, and the
targets: bounce median <= 15 mm, no wrong prediction, <= 1 % predictions lost (outside the
outage's flight), every other shot predicted, recovery within one flight, TrajectoryPrediction
held some predictions back (the outage's backlog arrives at once and its max_input_lag_s holds
them back), the control side never restarted, and the loss really applied (the relay dropped
frames). Two timing targets are reported, and asserted only with --assert-timing (a quiet
machine): latency p99 <= 5 ms + the link delay, and no stale prediction (none received more
than 0.2 s after its stamp). On a machine loaded by stress-ng they are the load's figures: the
recorder itself receives late when it is starved (15 "stale" predictions once, the oldest
0.67 s, with the gate holding the outage's backlog back as it should). Where network namespaces cannot be created (not root), it
prints a SKIP line and writes a JUnit case marked <skipped>, which scripts/count_results.py
counts as skipped, not passed.
usage: check_two_machines.py [--xunit FILE] [--shots N] [--assert-timing]"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DELAY_MS, LOSS, SEED, OUTAGE_S = 1.0, 0.01, 1, 1.0  # seed 1: the demo's default scene


def timing_targets(s):
    """[(met, text)] of the timing targets: latency p99 <= 5 ms + the link delay, no prediction
    received more than stale_after_s after its stamp."""
    c = s["check"]
    p99 = s.get("latency_p99_s")
    met = p99 is not None and p99 <= 0.005 + DELAY_MS / 1e3
    return [(met, "latency p99 %r s %s 5 ms + %g ms" % (p99, "<=" if met else ">", DELAY_MS)),
            (c["stale_predictions"] == 0,
             "%d stale predictions (received more than %g s after their stamp; oldest %r s)"
             % (c["stale_predictions"], c["stale_after_s"], c["max_prediction_age_s"]))]


def targets(s, shots, assert_timing=False):
    """The failed targets of summary `s` (empty: all met). The timing targets are figures of
    the machine's load as much as of the code: asserted only with assert_timing (a run on a
    quiet machine), otherwise reported (docs/design/testing.md: numbers are measured, not
    asserted in a timed test)."""
    c = s["check"]
    r = s.get("link_relay") or {}
    checks = [
        (s.get("machines") == 2, "machines %r != 2" % s.get("machines")),
        (abs(s.get("link_delay_s", -1) - DELAY_MS / 1e3) < 1e-9, "link_delay_s %r" % s.get("link_delay_s")),
        (abs(s.get("link_loss", -1) - LOSS) < 1e-9, "link_loss %r" % s.get("link_loss")),
        (abs(s.get("link_outage_s", -1) - OUTAGE_S) < 1e-9, "link_outage_s %r" % s.get("link_outage_s")),
        (s.get("shots_predicted") is not None
         and s["shots_predicted"] >= shots - c.get("shots_during_fault", 0),
         "shots predicted %r of %d (%r during the outage)"
         % (s.get("shots_predicted"), shots, c.get("shots_during_fault"))),
        (s.get("bounce_error_median_m") is not None and s["bounce_error_median_m"] <= 0.015,
         "bounce median %r m > 0.015 m" % s.get("bounce_error_median_m")),
        (c["wrong_predictions"] == 0, "%d wrong predictions: %s" % (c["wrong_predictions"],
                                                                 c["wrong_prediction_examples"])),
        (c["predictions_lost_share"] is not None and c["predictions_lost_share"] <= 0.01,
         "predictions lost %r > 1 %%" % c["predictions_lost_share"]),
        (c["shots_predicted_checked"] >= shots - c.get("shots_during_fault", 0),
         "checker: %r of %d shots predicted (%r during the outage)"
         % (c["shots_predicted_checked"], shots, c.get("shots_during_fault"))),
        (c.get("recovered_within_one_flight") is True,
         "not recovered within one flight after the outage: %r" % c.get("recovered_within_one_flight")),
        ((c.get("diag_predictions_held_back") or 0) >= 1,
         "TrajectoryPrediction held nothing back (%r): the outage's backlog never reached it"
         % c.get("diag_predictions_held_back")),
        (s["control_manager_restarted"] is False,
         "the control side's manager restarted (or its pid was not found): %r"
         % s["control_manager_restarted"]),
        ((r.get("dropped") or 0) >= 1, "the link dropped nothing (%r): the loss was not applied" % r),
    ]
    if assert_timing:
        checks += timing_targets(s)
    return [why for ok, why in checks if not ok]


def write_xunit(path, status, message, seconds):
    suite = ET.Element("testsuite", name="two_machines", tests="1", errors="0",
                       failures="1" if status == "failed" else "0",
                       skipped="1" if status == "skipped" else "0", time="%.1f" % seconds)
    case = ET.SubElement(suite, "testcase", classname="two_machines",
                         name="pipeline_on_two_machines", time="%.1f" % seconds)
    if status == "failed":
        ET.SubElement(case, "failure", message=message.splitlines()[0] if message else "failed").text = message
    elif status == "skipped":
        ET.SubElement(case, "skipped", message=message)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--xunit")
    # 6: the outage falls in flight 3 and at least two flights launch after it ends (with 4,
    # a fault placed late on a loaded machine once left none, and recovery was unmeasurable).
    ap.add_argument("--shots", type=int, default=6)
    ap.add_argument("--assert-timing", action="store_true",
                    help="also fail on the timing targets (latency p99, stale predictions): a quiet machine")
    ap.add_argument("extra", nargs="*", help="more scripts/two_machines options (after --)")
    args = ap.parse_args()
    t0 = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "two_machines.json")
        cmd = [os.path.join(ROOT, "scripts", "two_machines"), "--no-build", "--fast",
               "--shots", str(args.shots), "--delay-ms", str(DELAY_MS), "--loss", str(LOSS),
               "--outage-s", str(OUTAGE_S), "--seed", str(SEED), "--json", out]
        cmd += args.extra
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=600)
        sys.stdout.write(p.stdout)
        if p.returncode == 77:
            line = [l for l in p.stdout.splitlines() if "SKIP" in l]
            msg = line[-1].split("SKIP:", 1)[-1].strip() if line else "no reason given"
            print("SKIP two_machines: " + msg)
            status, message = "skipped", msg
        elif p.returncode != 0:
            status, message = "failed", "scripts/two_machines exited %d:\n%s" % (p.returncode, p.stdout[-3000:])
        else:
            with open(out) as f:
                s = json.load(f)
            failed = targets(s, args.shots, args.assert_timing)
            status = "failed" if failed else "passed"
            message = "; ".join(failed)
            if not args.assert_timing:
                for met, text in timing_targets(s):
                    print("two_machines timing (reported, not asserted): %s: %s"
                          % (text, "met" if met else "not met"))
            print("two_machines targets: %s%s" % (status, (": " + message) if failed else ""))
    if args.xunit:
        write_xunit(args.xunit, status, message, time.time() - t0)
    return 1 if status == "failed" else 0


if __name__ == "__main__":
    sys.exit(main())
