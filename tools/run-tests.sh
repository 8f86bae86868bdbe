#!/usr/bin/env bash
# README command 2: install, build, and run every test, in three levels:
#   1. the Release build (build/) and its whole ctest suite, FreeCAD, the glTF validator and
#      Draco decoder and the format check included;
#   2. the same suite under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan,
#      tools/run-sanitizers.sh; smaller inputs where size adds no coverage);
#   3. every fuzz target for FUZZ_SECONDS (default 15) each, from the same instrumented
#      build (tools/run-fuzz.sh).
# A level that fails does not stop the later ones; the run fails at the end. The last
# lines give each level's time and the counts of tests run, passed, failed and skipped
# (tools/test_summary.py; a skip not listed in tests/allowed_skips.txt is a failure).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
npm ci --prefix tests/exporters/gltf/js --no-audit --no-fund  # gltf_node_check's validator and draco3d

BUILD_DIR=${BUILD_DIR:-build}
ASAN_BUILD_DIR=${ASAN_BUILD_DIR:-build-asan}
mkdir -p "$BUILD_DIR"
timings=()
status=0
# level NAME COMMAND...: run it, note its time, remember a failure.
level() {
  local name=$1 t0=$SECONDS rc=0
  shift
  echo "== $name"
  "$@" || rc=$?
  timings+=("$(printf '%-22s %4d s%s' "$name" $((SECONDS - t0)) "$([ $rc = 0 ] || echo '  FAILED')")")
  [ $rc = 0 ] || status=1
}

level "release build" bash tools/build.sh
level "release tests" ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" \
  --output-junit "$PWD/$BUILD_DIR/junit.xml"
level "sanitizers" env BUILD_DIR="$ASAN_BUILD_DIR" JUNIT="$BUILD_DIR/junit-asan.xml" \
  bash tools/run-sanitizers.sh
level "fuzzing" env BUILD_DIR="$ASAN_BUILD_DIR" FUZZ_SECONDS="${FUZZ_SECONDS:-15}" bash tools/run-fuzz.sh

echo "== times (this machine: $(nproc) cores)"
printf '   %s\n' "${timings[@]}"
summary=(release="$BUILD_DIR/junit.xml" sanitizers="$BUILD_DIR/junit-asan.xml")
[ -f "$ASAN_BUILD_DIR/fuzz_counts.txt" ] && summary+=(--extra "fuzz targets=$(cat "$ASAN_BUILD_DIR/fuzz_counts.txt")")
python3 tools/test_summary.py "${summary[@]}" || status=1
exit $status
