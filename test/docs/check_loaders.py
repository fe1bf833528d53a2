#!/usr/bin/python3
"""Every nodelet loader (`<node pkg="nodelet" ... args="load ...">`) in launch/*.launch and
test/rostest/*.test runs under scripts/loader_guard (issue 17): the guard starts it without a
bond and does the bond's jobs (docs/design/two_machines.md). A loader without it would be bonded
again: "Bond broken" when its manager is slow to load, and nobody reloading it after a manager
crash. Prints one line per loader without the guard and exits 1 on any; `--xunit FILE` also
writes a JUnit XML (one case per file)."""
import glob
import os
import re
import sys
import xml.etree.ElementTree as ET
import xml.sax.saxutils

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GUARD = "$(find topspin)/scripts/loader_guard"


def unguarded(path):
    """(line, node name) of each loader in `path` whose launch-prefix is not the guard."""
    text = open(path, encoding="utf-8").read()
    found = []
    for node in ET.fromstring(text).iter("node"):
        if node.get("pkg") == "nodelet" and (node.get("args") or "").split()[:1] == ["load"]:
            if node.get("launch-prefix") != GUARD:
                name = node.get("name")
                m = re.search(r'name="%s"' % re.escape(name or ""), text)
                found.append((text[:m.start()].count("\n") + 1 if m else 0, name))
    return found


def main(argv):
    xunit = argv[argv.index("--xunit") + 1] if "--xunit" in argv else None
    files = sorted(glob.glob(os.path.join(ROOT, "launch", "*.launch")) +
                   glob.glob(os.path.join(ROOT, "test", "rostest", "*.test")))
    cases = []
    for path in files:
        rel = os.path.relpath(path, ROOT)
        errs = ["%s:%d: loader '%s' has no launch-prefix=\"%s\"" % (rel, line, name, GUARD)
                for line, name in unguarded(path)]
        cases.append((rel, errs))
        for e in errs:
            print(e)
    failed = sum(1 for _, e in cases if e)
    print("%s %d launch files, %d loaders without the guard" % (
        "FAIL" if failed else "ok  ", len(cases), sum(len(e) for _, e in cases)))
    if xunit:
        os.makedirs(os.path.dirname(os.path.abspath(xunit)), exist_ok=True)
        with open(xunit, "w", encoding="utf-8") as f:
            f.write('<?xml version="1.0" encoding="utf-8"?>\n')
            f.write('<testsuite name="check_loaders" tests="%d" failures="%d" errors="0">\n'
                    % (len(cases), failed))
            for rel, errs in cases:
                case = re.sub(r"[^A-Za-z0-9_]", "_", rel)
                f.write('  <testcase classname="Loaders" name="%s"' % case)
                if errs:
                    msg = xml.sax.saxutils.escape("\n".join(errs), {'"': "&quot;"})
                    f.write('>\n    <failure message="%s"/>\n  </testcase>\n' % msg)
                else:
                    f.write("/>\n")
            f.write("</testsuite>\n")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
