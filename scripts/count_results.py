#!/usr/bin/python3
"""Counts gtest/rostest JUnit results under a folder; prints failures, skipped cases (each with
its reason, and `N skipped`: never counted as passed) and `N passed, N failed`.

Exit status: 0 only when at least one test ran, none failed and --expect-rc is 0."""
import argparse
import pathlib
import sys
import xml.etree.ElementTree as ET


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("--expect-rc", type=int, default=0,
                    help="exit status of the build/test run; non-zero fails the suite")
    args = ap.parse_args()
    passed = failed = 0
    skipped = []
    failures = []
    root = pathlib.Path(args.results)
    for f in sorted(root.rglob("*.xml")) if root.exists() else []:
        try:
            tree = ET.parse(f)
        except ET.ParseError as e:
            failed += 1
            failures.append(f"{f.name}: unreadable result file ({e})")
            continue
        cases = list(tree.iter("testcase"))
        if not cases:
            # A rostest whose node never reported writes a suite with errors but no cases.
            for suite in tree.iter("testsuite"):
                if int(suite.get("errors", 0)) + int(suite.get("failures", 0)) > 0:
                    failed += 1
                    failures.append(f"{f.name}: suite '{suite.get('name')}' errored")
            continue
        for c in cases:
            bad = c.find("failure") is not None or c.find("error") is not None
            if bad:
                failed += 1
                node = c.find("failure") if c.find("failure") is not None else c.find("error")
                msg = (node.get("message") or node.text or "").strip().splitlines()
                failures.append(f"{c.get('classname')}.{c.get('name')}: "
                                f"{msg[0] if msg else 'failed'}")
            elif c.find("skipped") is not None:
                why = (c.find("skipped").get("message") or "").strip()
                skipped.append(f"{c.get('classname')}.{c.get('name')}: {why or 'skipped'}")
            else:
                passed += 1
    for line in failures:
        print("FAILED", line)
    for line in skipped:
        print("SKIPPED", line)
    if skipped:
        print(f"{len(skipped)} skipped")
    if args.expect_rc != 0:
        print(f"test build/run exited {args.expect_rc}")
    print(f"{passed} passed, {failed} failed")
    ok = failed == 0 and passed > 0 and args.expect_rc == 0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
