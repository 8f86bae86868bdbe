#!/usr/bin/env bash
# The long level, not part of tools/run-tests.sh (17.4 minutes on a clean clone on a 2-core
# machine, target 15; README "Tests"): the sanitizer suite at full sizes. In the instrumented build
# (tools/sanitizer-build.sh, ${BUILD_DIR:-build-asan}) it runs every test that
# tools/run-sanitizers.sh runs, with BODYSKIN_FULL_SIZES=1 (tests/sanitized.h: all four
# bodies, the finest tessellation tolerances), and the whole-body CLI, batch and exporter
# tests that the quick level leaves out (run-sanitizers.sh, LONG_TESTS). Not yet timed as a
# whole (the whole-body tests take one to six minutes each there). Then every fuzz target
# for FUZZ_SECONDS (default 120) each.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
export BODYSKIN_FULL_SIZES=1
SANITIZER_LONG=1 bash tools/run-sanitizers.sh
FUZZ_SECONDS="${FUZZ_SECONDS:-120}" bash tools/run-fuzz.sh
