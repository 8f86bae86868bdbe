#!/usr/bin/env bash
# Peak memory of the readers and the pipeline on a 5-million-point scan, as binary PLY
# and as text columns (XYZ): the maximum resident set (GNU time -v) of `bodyskin info`
# and `bodyskin reconstruct` against the 1 GB budget (issue 6). Exits 1 when one is over.
#
#   BUILD_DIR=build bench/bench_memory.sh
#   KEEP=dir      keep the scan (and reuse it on the next run) in dir
#
# The scan is the bundled body through the simulator with a dense scanner
# (--leds 768 --step 1.6: about 5.2M points with walls, floor, secondary
# reflections and outliers), written as binary PLY with intensity (28 bytes a point).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
BIN="$BUILD_DIR/bodyskin"
LIMIT_KB=$((1024 * 1024))
work=${KEEP:-$(mktemp -d)}
mkdir -p "$work"
[ -n "${KEEP:-}" ] || trap 'rm -rf "$work"' EXIT
scan="$work/scan_5m.ply"

if [ ! -s "$scan" ]; then
  "$BIN" simulate samples/mh_body_neutral.obj -o "$scan" --leds 768 --step 1.6 --seed 1 >/dev/null
fi
points=$(grep -a -m1 '^element vertex' "$scan" | awk '{print $3}')
echo "scan: $points points, $(($(stat -c %s "$scan") / 1048576)) MiB ($scan)"

status=0
measure() {  # label, command...
  local label=$1
  shift
  local log="$work/time_$label.txt"
  local code=0
  /usr/bin/time -v "$@" >"$work/out_$label.txt" 2>"$log" || code=$?
  local rss wall
  rss=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$log")
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$log")
  local verdict="under"
  [ "$rss" -le "$LIMIT_KB" ] || { verdict="OVER"; status=1; }
  printf '%-15s exit %d  max RSS %7.1f MiB (%5.1f%% of 1 GiB, %s)  wall %s  %.0f bytes/point\n' \
    "$label" "$code" "$(echo "$rss / 1024" | bc -l)" "$(echo "100 * $rss / $LIMIT_KB" | bc -l)" \
    "$verdict" "$wall" "$(echo "1024 * $rss / $points" | bc -l)"
  [ "$code" -eq 0 ] || { tail -1 "$log"; status=1; }
}
measure info "$BIN" info "$scan"
measure reconstruct "$BIN" reconstruct "$scan" -o "$work/body.stl" --report "$work/report.json"

# The same points as text columns (x y z intensity, one point a line): the text reader.
text="$work/scan_5m.xyz"
if [ ! -s "$text" ]; then
  "$BIN" simulate samples/mh_body_neutral.obj -o "$work/ascii.ply" --leds 768 --step 1.6 --seed 1 \
    --ascii >/dev/null
  awk 'body { print } /^end_header/ { body = 1 }' "$work/ascii.ply" >"$text"
  rm -f "$work/ascii.ply"
fi
echo "text: $(wc -l <"$text") lines, $(($(stat -c %s "$text") / 1048576)) MiB ($text)"
measure info_xyz "$BIN" info "$text"
measure reconstruct_xyz "$BIN" reconstruct "$text" -o "$work/body_xyz.stl"
exit $status
