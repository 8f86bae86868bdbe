#!/usr/bin/env python3
"""Scans whose density varies 10x between regions (issue 13, point 2), from a dense one.

    build/bodyskin simulate samples/mh_body_neutral.obj --step 1.5 --leds 96 --ascii -o dense.ply
    tools/thin-scan.py dense.ply thin.ply MODE [--keep-one-in N] [--seed S]

Every point of the dense region is kept, one in N (default 10) elsewhere; MODE says where
the dense region is (mm, Z up, the subject facing -y as `simulate` stands it):
  feet   below 500 mm        top    above 1000 mm
  front  in front of the body's mid-plane (y below the median y of the bright points
         within 600 mm of the axis, per 100 mm band: the legs stand behind the feet)
  back   behind it
  bands  alternate 200 mm bands, from the floor
Reads and writes ascii PLY (x y z and whatever follows on each vertex line).
"""
import argparse
import random

DENSE = {
    "feet": lambda x, y, z: z < 500,
    "top": lambda x, y, z: z > 1000,
    "front": None,  # by the body's mid-plane (mid_planes)
    "back": None,
    "bands": lambda x, y, z: int(z // 200) % 2 == 0,
}


def mid_planes(rows):
    """The median y of the bright points (intensity > 0.25) near the axis, per 100 mm band."""
    ys = {}
    for r in rows:
        if len(r) > 3 and r[3] > 0.25 and abs(r[0]) < 600 and abs(r[1]) < 600:
            ys.setdefault(int(r[2] // 100), []).append(r[1])
    return {b: sorted(v)[len(v) // 2] for b, v in ys.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("mode", choices=sorted(DENSE))
    ap.add_argument("--keep-one-in", type=int, default=10)
    ap.add_argument("--seed", type=int, default=5)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    with open(a.input) as f:
        lines = f.read().split("\n")
    if "format ascii 1.0" not in lines[:3]:
        raise SystemExit(f"error: {a.input}: not an ascii PLY (simulate --ascii writes one)")
    end = lines.index("end_header")
    body = [line for line in lines[end + 1:] if line.strip()]
    dense = DENSE[a.mode]
    if dense is None:
        mids = mid_planes([list(map(float, line.split()[:4])) for line in body])
        side = 1 if a.mode == "front" else -1
        dense = lambda x, y, z: side * (y - mids.get(int(z // 100), 0.0)) < 0
    kept = []
    for line in body:
        x, y, z = map(float, line.split()[:3])
        if dense(x, y, z) or rng.randrange(a.keep_one_in) == 0:
            kept.append(line)
    header = [f"element vertex {len(kept)}" if l.startswith("element vertex") else l for l in lines[:end + 1]]
    with open(a.output, "w") as f:
        f.write("\n".join(header + kept) + "\n")
    print(f"{a.output}: {len(kept)} points")


if __name__ == "__main__":
    main()
