#!/usr/bin/python3
"""Runs gui_test.py inside FreeCAD under Xvfb and reports its result.

    /usr/bin/python3 freecad_plugin/tests/run_gui_test.py --cli build/bodyskin \
        [--screenshot freecad_plugin/doc/freecad_body.png] [--patch-size 50]

Needs Debian's `freecad`, `xvfb` and `xauth` (tools/install-deps.sh installs them).
Exit 0 when every check passed.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PLUGIN = os.path.dirname(HERE)
TIMEOUT_S = 600


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default=os.environ.get("BODYSKIN_CLI", ""))
    ap.add_argument("--screenshot", default="")
    ap.add_argument("--patch-size", default="")
    a = ap.parse_args()
    for tool in ("xvfb-run", "freecad"):
        if not shutil.which(tool):
            print(f"error: {tool} not found (tools/install-deps.sh installs it)")
            return 1
    scratch = tempfile.mkdtemp(prefix="bodyskin-gui-")
    result = os.path.join(scratch, "result.json")
    shot = os.path.abspath(a.screenshot) if a.screenshot else os.path.join(scratch, "body.png")
    env = dict(os.environ, HOME=os.path.join(scratch, "home"), BODYSKIN_GUI_RESULT=result,
               BODYSKIN_SCREENSHOT=shot, BODYSKIN_GUI_PATCH_SIZE=a.patch_size,
               QTWEBENGINE_DISABLE_SANDBOX="1")  # as root the Start page needs it
    env.pop("XDG_DATA_HOME", None)
    env.pop("XDG_CONFIG_HOME", None)
    if a.cli:
        env["BODYSKIN_CLI"] = os.path.abspath(a.cli)
    os.makedirs(env["HOME"])
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "freecad",
           os.path.join(HERE, "gui_test.py"), "-M", PLUGIN]
    try:
        proc = subprocess.run(cmd, env=env, timeout=TIMEOUT_S, capture_output=True, text=True)
    except subprocess.TimeoutExpired:
        print(f"error: FreeCAD did not finish in {TIMEOUT_S} s")
        return 1
    if not os.path.isfile(result):
        print(f"error: FreeCAD exited {proc.returncode} without a result")
        print(proc.stdout[-4000:], proc.stderr[-4000:])
        return 1
    with open(result) as f:
        r = json.load(f)
    print(json.dumps(r["facts"], indent=2))
    print(f"screenshot: {shot}")
    for failure in r["failures"]:
        print("FAIL:", failure)
    if r["failures"] or proc.returncode != 0:
        print(proc.stderr[-2000:])
        return 1
    print("gui test: all checks passed")
    shutil.rmtree(os.path.join(scratch, "home"), ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
