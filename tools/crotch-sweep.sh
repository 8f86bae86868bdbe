#!/usr/bin/env bash
# The crotch on ring scans of bodies with their thighs brought together (issue 13, point 3):
# each of the four bodies of tests/data/bodies posed by `bodyskin simulate --thigh-gap`
# (0: as they are, 30-37 mm apart) and scanned with the default booth at several seeds and
# turns, reconstructed, and the crotch found compared with the posed mesh's (the truth
# file's legs.crotch_z_mm). Prints a row per scan and, per gap, how many come within 25 mm.
#
#   tools/crotch-sweep.sh [BUILD_DIR] [WORK_DIR]     (default build, a temporary directory)
#
# 68 scans (the female and raw bodies cannot be brought to 10 mm); about 3 minutes on 2 cores.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
work=${2:-$(mktemp -d)}
bodyskin=$build/bodyskin
[ -x "$bodyskin" ] || { echo "error: $bodyskin not built" >&2; exit 2; }
mkdir -p "$work"

cases() {
  for body in raw neutral female male; do
    for gap in 0 20 16 12 10; do
      for seed in 2 3; do echo "$body $gap $seed $((seed * 37))"; done
    done
  done
  for body in raw neutral male; do
    for gap in 16 12 10; do
      echo "$body $gap 3 74"; echo "$body $gap 2 111"; echo "$body $gap 4 0"; echo "$body $gap 5 30"
    done
  done
}

one() {  # body gap seed turn
  local f="$work/$1_g$2_s$3_r$4" pose=()
  [ "$2" != 0 ] && pose=(--thigh-gap "$2")
  "$bodyskin" simulate "$root/tests/data/bodies/mh_body_$1.obj" -o "$f.ply" --truth "$f.truth.json" \
    --seed "$3" --rotate "$4" "${pose[@]}" >/dev/null 2>&1 || return 0  # a gap it cannot reach
  "$bodyskin" reconstruct "$f.ply" --report "$f.report.json" -o "$f.stl" >/dev/null 2>&1 || true
  python3 - "$f" "$1" "$2" > "$f.row" <<'EOF'
import json, sys
f, body, gap = sys.argv[1:]
r, t = json.load(open(f + ".report.json")), json.load(open(f + ".truth.json"))
name = f.rsplit("/", 1)[-1]
if "error" in r:
    print(f"{name} {gap} error {r['error']['message'][:80]}")
else:
    e = r["landmarks_mm"]["crotch"][2] - t["legs"]["crotch_z_mm"]
    print(f"{name} {gap} {e:+.0f} area {100 * (r['area_m2'] / t['area_m2'] - 1):+.2f} % "
          f"volume {100 * (r['volume_m3'] / t['volume_m3'] - 1):+.2f} % watertight {r['watertight']}")
EOF
  rm -f "$f.ply" "$f.stl"
}
export -f one
export bodyskin root work

# Each scan's row in a file of its own: parallel jobs writing one stream interleave.
cases | xargs -P "$(nproc)" -L1 bash -c 'one "$@"' _
cat "$work"/*.row | sort > "$work/rows.txt"
cat "$work/rows.txt"
python3 - "$work/rows.txt" <<'EOF'
import statistics, sys
by = {}
for line in open(sys.argv[1]):
    if not line.strip():
        continue
    name, gap, err = line.split()[:3]
    by.setdefault(int(gap), []).append(None if err == "error" else float(err))
for gap in sorted(by):
    v = [e for e in by[gap] if e is not None]
    ok = sum(abs(e) <= 25 for e in v)
    label = "as they are" if gap == 0 else f"{gap} mm"
    print(f"thighs {label}: {ok} of {len(by[gap])} within 25 mm, median {statistics.median(v):+.0f},"
          f" {min(v):+.0f} … {max(v):+.0f} mm" + (f", {len(by[gap]) - len(v)} failed" if len(v) < len(by[gap]) else ""))
EOF
