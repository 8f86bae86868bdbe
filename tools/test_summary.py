#!/usr/bin/env python3
"""Count the tests of one or more ctest JUnit files (ctest --output-junit) and say so.

    test_summary.py LEVEL=FILE.xml [LEVEL=FILE.xml ...] [--extra LEVEL=PASSED/FAILED]

Prints, per level and in all: tests run, passed, failed and skipped, with the skipped
names and their reasons. A skip is a failure unless tests/allowed_skips.txt names it with
a reason that holds on the README's fresh machine (root-only cases). --extra adds a level
that is not ctest (the fuzz targets). The last line is "N passed, N failed, N skipped".
Exit status 1 when anything failed, a skip is not allowed, or a file has no test at all.
"""
import pathlib
import sys
import xml.etree.ElementTree as ET

ALLOWED = pathlib.Path(__file__).resolve().parent.parent / "tests" / "allowed_skips.txt"


def allowed_skips():
    names = {}
    for line in ALLOWED.read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, _, reason = line.strip().partition(" ")
            names[name] = reason.strip()
    return names


def skip_reason(case):
    out = case.findtext("system-out") or ""
    lines = [l for l in out.splitlines() if l.strip()]
    for i, l in enumerate(lines):
        if l.endswith(": Skipped") and i + 1 < len(lines):
            return lines[i + 1].strip()
    return "skipped"


def main(argv):
    allowed = allowed_skips()
    totals = [0, 0, 0]  # passed, failed, skipped
    bad = False
    extras = []
    args = list(argv)
    while "--extra" in args:
        i = args.index("--extra")
        extras.append(args[i + 1])
        del args[i:i + 2]
    for arg in args:
        level, _, path = arg.partition("=")
        if not pathlib.Path(path).is_file():
            print(f"{level}: no test report ({path}): the level did not run its tests")
            bad = True
            continue
        root = ET.parse(path).getroot()
        passed, failed, skipped = [], [], []
        for case in root.iter("testcase"):
            status = case.get("status")
            name = case.get("name")
            if status == "run":
                passed.append(name)
            elif status in ("notrun", "disabled") and case.find("skipped") is not None:
                skipped.append((name, skip_reason(case)))
            else:
                failed.append(name)
        run = len(passed) + len(failed) + len(skipped)
        print(f"{level}: {run} tests, {len(passed)} passed, {len(failed)} failed, "
              f"{len(skipped)} skipped")
        for name in failed:
            print(f"   failed: {name}")
        for name, reason in skipped:
            ok = name in allowed
            print(f"   skipped: {name} ({reason})" + ("" if ok else "  -- NOT ALLOWED"))
            bad = bad or not ok
        if run == 0:
            print(f"   no test ran in {path}")
            bad = True
        totals[0] += len(passed)
        totals[1] += len(failed)
        totals[2] += len(skipped)
    for extra in extras:
        level, _, counts = extra.partition("=")
        p, _, f = counts.partition("/")
        print(f"{level}: {int(p) + int(f)} runs, {p} passed, {f} failed")
        totals[0] += int(p)
        totals[1] += int(f)
    print(f"all levels: {totals[0]} passed, {totals[1]} failed, {totals[2]} skipped")
    print(f"{totals[0]} passed, {totals[1]} failed, {totals[2]} skipped")
    return 1 if bad or totals[1] else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
