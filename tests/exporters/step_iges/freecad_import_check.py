# Imports bodyskin's STEP and IGES files in FreeCAD (run by freecadcmd from
# freecad_import_test.cpp) and checks what a FreeCAD user would get.
#
# Input: the environment variable BODYSKIN_FREECAD_CASES names a JSON file, a list of
#   {"file": path, "kind": "solid" | "faces", "faces": n, "figures": bool,
#    "area_mm2": a, "volume_mm3": v}
# "solid": Part.read gives one valid solid whose shells are all closed, n faces, Volume
# and Area within 1e-6 relative of the figures. "faces" (IGES trimmed faces): n valid
# faces with that Area; sewn (Shape.sewShape, as a user would), one closed shell whose
# solid has that Volume. With "figures" false, Area and Volume are printed, not checked.
# Exit code 0 when every case passes, 1 when one fails, 2 on an error in this script
# (freecadcmd exits 0 on an uncaught exception, so every path ends in sys.exit).
import json
import os
import sys
import time
import traceback

REL_TOL = 1e-6


def rel(a, b):
    return abs(a - b) / abs(b)


def check(case, failures):
    import Part

    path = case["file"]
    start = time.time()
    shape = Part.read(path)
    read_s = time.time() - start
    problems = []
    if not shape.isValid():
        problems.append("shape.isValid() is False")
    if len(shape.Faces) != case["faces"]:
        problems.append("%d faces, expected %d" % (len(shape.Faces), case["faces"]))
    if case["figures"] and rel(shape.Area, case["area_mm2"]) > REL_TOL:
        problems.append("Area %.10g, expected %.10g" % (shape.Area, case["area_mm2"]))
    if case["kind"] == "solid":
        if len(shape.Solids) != 1:
            problems.append("%d solids, expected 1" % len(shape.Solids))
        volume = shape.Volume
    else:
        if shape.Solids or shape.Shells:
            problems.append("trimmed faces came with solids or shells")
        shape = shape.copy()
        shape.sewShape()
        if len(shape.Shells) != 1:
            problems.append("sewn: %d shells, expected 1" % len(shape.Shells))
        volume = Part.Solid(shape.Shells[0]).Volume if shape.Shells else 0.0
    open_shells = [s for s in shape.Shells if not s.isClosed()]
    if not shape.Shells or open_shells:
        problems.append("%d shells, %d of them open" % (len(shape.Shells), len(open_shells)))
    if case["figures"] and rel(volume, case["volume_mm3"]) > REL_TOL:
        problems.append("Volume %.10g, expected %.10g" % (volume, case["volume_mm3"]))
    print("%s: %s, %d faces, area %.10g (rel %.2g), volume %.10g (rel %.2g), read in %.1f s"
          % (os.path.basename(path), "ok" if not problems else "FAILED", len(shape.Faces),
             shape.Area, rel(shape.Area, case["area_mm2"]), volume,
             rel(volume, case["volume_mm3"]), read_s))
    for p in problems:
        failures.append("%s: %s" % (path, p))


def main():
    with open(os.environ["BODYSKIN_FREECAD_CASES"]) as f:
        cases = json.load(f)
    failures = []
    for case in cases:
        check(case, failures)
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


try:
    code = main()
except BaseException:
    traceback.print_exc()
    code = 2
sys.stdout.flush()
sys.exit(code)
