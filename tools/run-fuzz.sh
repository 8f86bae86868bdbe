#!/usr/bin/env bash
# Run each libFuzzer target of tests/fuzz for a bounded time, as many at once as there are
# cores; fails on a crash. The targets come from the instrumented build of
# tools/sanitizer-build.sh (clang, ASan + UBSan, ${BUILD_DIR:-build-asan}), the one the
# sanitizer suite uses: after tools/run-sanitizers.sh nothing is compiled again.
#
#   tools/run-fuzz.sh [TARGET...]        TARGET: ply pcd text obj stl reconstruct manifest names
#                                        option_value (default: all)
#   FUZZ_SECONDS=20                      time per target
#
# The committed corpus (tests/fuzz/corpus/<target>/: hand-made seeds and what earlier
# campaigns found) is read, not written: new inputs the fuzzer finds go to
# $BUILD_DIR/corpus/<target>/ (out of git) and make later runs start further.
# FUZZ_MERGE=1 (a campaign, e.g. FUZZ_SECONDS=600) then adds to the committed corpus the
# inputs that reach code it does not (libFuzzer -merge=1 counting edges only, not hit
# counts, which keeps it small); commit what it adds. A crash leaves $BUILD_DIR/crashes/<target>-crash-*;
# once fixed, copy it to tests/fuzz/regressions/<target>/ under a name saying what
# it guards, so that test_fuzz_replay runs it in the normal suite.
# $BUILD_DIR/fuzz_counts.txt gets "CLEAN/CRASHED" (tools/test_summary.py --extra).
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/sanitizer-build.sh
export ASAN_OPTIONS=detect_leaks=1
FUZZ_SECONDS=${FUZZ_SECONDS:-20}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(ply pcd text obj stl reconstruct manifest names option_value)

configure_sanitizer_build
cmake --build "$BUILD_DIR" -j"$(nproc)" --target "${targets[@]/#/fuzz_}"

# One target: its run, then (FUZZ_MERGE=1) the merge into the committed corpus.
fuzz_one() {
  local t=$1 max_len=8192
  # The pipeline target takes a sparse body scan as a seed (37 kB); the readers'
  # bugs show on small files, where the fuzzer runs fastest.
  [ "$t" = reconstruct ] && max_len=65536
  mkdir -p "$BUILD_DIR/corpus/$t" "$BUILD_DIR/crashes"
  "$BUILD_DIR/tests/fuzz/fuzz_$t" "$BUILD_DIR/corpus/$t" "tests/fuzz/corpus/$t" \
    -max_total_time="$FUZZ_SECONDS" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$BUILD_DIR/crashes/$t-" -print_final_stats=1 >"$BUILD_DIR/fuzz_$t.log" 2>&1 || return 1
  if [ "${FUZZ_MERGE:-0}" = 1 ]; then
    "$BUILD_DIR/tests/fuzz/fuzz_$t" -merge=1 -use_counters=0 -max_len="$max_len" \
      "tests/fuzz/corpus/$t" "$BUILD_DIR/corpus/$t" >"$BUILD_DIR/merge_$t.log" 2>&1 || return 1
  fi
}

for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$(nproc)" ]; do wait -n || true; done
  echo "== fuzz_$t: ${FUZZ_SECONDS}s (log $BUILD_DIR/fuzz_$t.log)"
  rm -f "$BUILD_DIR/fuzz_$t.status"
  (
    rc=0
    fuzz_one "$t" || rc=$?
    echo "$rc" >"$BUILD_DIR/fuzz_$t.status"
  ) &
done
wait
failed=()
for t in "${targets[@]}"; do
  if [ "$(cat "$BUILD_DIR/fuzz_$t.status" 2>/dev/null)" = 0 ]; then
    echo "== fuzz_$t: clean"
    grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "$BUILD_DIR/fuzz_$t.log" |
      sed 's/^/   /'
  else
    echo "   FAILED: fuzz_$t found a crash; see $BUILD_DIR/fuzz_$t.log and $BUILD_DIR/crashes/"
    grep -E 'ERROR: |runtime error|SUMMARY' "$BUILD_DIR/fuzz_$t.log" | head -5 | sed 's/^/   /'
    failed+=("$t")
  fi
done
[ "${FUZZ_MERGE:-0}" = 1 ] && echo "committed corpus: $(find tests/fuzz/corpus -type f | wc -l) files"
echo "$((${#targets[@]} - ${#failed[@]}))/${#failed[@]}" >"$BUILD_DIR/fuzz_counts.txt"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz targets with crashes: ${failed[*]}"
  exit 1
fi
