#!/usr/bin/env bash
# Build the libFuzzer targets of tests/fuzz with clang (ASan + UBSan) into
# ${BUILD_DIR:-build-fuzz} and run each for a bounded time; fails on a crash.
#
#   tools/run-fuzz.sh [TARGET...]        TARGET: ply text obj stl reconstruct manifest names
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
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-fuzz}
FUZZ_SECONDS=${FUZZ_SECONDS:-20}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(ply text obj stl reconstruct manifest names option_value)

CC=clang CXX=clang++ cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBODYSKIN_FUZZ=ON -DBODYSKIN_BUILD_TESTS=OFF -DBODYSKIN_BUILD_BENCH=OFF -DBODYSKIN_TBBMALLOC=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
  >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target "${targets[@]/#/fuzz_}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
failed=()
for t in "${targets[@]}"; do
  # The pipeline target takes a sparse body scan as a seed (37 kB); the readers'
  # bugs show on small files, where the fuzzer runs fastest.
  max_len=8192
  [ "$t" = reconstruct ] && max_len=65536
  mkdir -p "$BUILD_DIR/corpus/$t" "$BUILD_DIR/crashes"
  log="$BUILD_DIR/fuzz_$t.log"
  echo "== fuzz_$t: ${FUZZ_SECONDS}s (log $log)"
  if "$BUILD_DIR/tests/fuzz/fuzz_$t" "$BUILD_DIR/corpus/$t" "tests/fuzz/corpus/$t" \
      -max_total_time="$FUZZ_SECONDS" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$BUILD_DIR/crashes/$t-" -print_final_stats=1 >"$log" 2>&1; then
    grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "$log" |
      sed 's/^/   /'
    if [ "${FUZZ_MERGE:-0}" = 1 ]; then
      before=$(ls "tests/fuzz/corpus/$t" | wc -l)
      "$BUILD_DIR/tests/fuzz/fuzz_$t" -merge=1 -use_counters=0 -max_len="$max_len" \
        "tests/fuzz/corpus/$t" "$BUILD_DIR/corpus/$t" >"$BUILD_DIR/merge_$t.log" 2>&1
      echo "   committed corpus: $before -> $(ls "tests/fuzz/corpus/$t" | wc -l) files"
    fi
  else
    echo "   FAILED: fuzz_$t found a crash; see $log and $BUILD_DIR/crashes/"
    grep -E 'ERROR: |runtime error|SUMMARY' "$log" | head -5 | sed 's/^/   /'
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz targets with crashes: ${failed[*]}"
  exit 1
fi
