# Sourced by tools/run-sanitizers.sh and tools/run-fuzz.sh: the one instrumented build both
# use, ${BUILD_DIR:-build-asan}. clang with AddressSanitizer (and LeakSanitizer),
# UndefinedBehaviorSanitizer and libFuzzer's coverage instrumentation (fuzzer-no-link), so
# that the unit tests under the sanitizers and the fuzz targets come from one compilation
# of the code instead of two (tools/run-tests.sh runs both; a build is ~5 minutes here).
# -O2 -gline-tables-only: what the sanitizers' reports need (file:line stacks) at a
# fraction of -g's compile time. -O2 rather than -O1 for the code under test: the whole
# build took 228 s against 220 s, the quick level's tests 152 s against 174 s (2 cores,
# 2026-12-25). The test programs' own sources at -O1 and without the fuzzer's
# coverage (a sixth of their compile time; the fuzz targets do not link them). Not -O0:
# inline functions and templates (Eigen's) instantiated there are COMDAT, and the linker
# may keep a test's -O0 copy for the library code too (the simulator tests ran 10-20x
# slower). Linked by lld (a third of GNU ld's time on these binaries). No benchmarks, no
# tools (tools/evaluate_bodies), no TBB malloc (ASan brings its own).
BUILD_DIR=${BUILD_DIR:-build-asan}

configure_sanitizer_build() {
  local generator=()  # Ninja for a new build directory (tools/build.sh)
  [ -f "$BUILD_DIR/CMakeCache.txt" ] || generator=(-G Ninja)
  CC=${CC:-clang} CXX=${CXX:-clang++} cmake -S . -B "$BUILD_DIR" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
    -DBODYSKIN_TEST_COMPILE_OPTIONS="-O1;-fno-sanitize=fuzzer-no-link" \
    -DBODYSKIN_FUZZ=ON -DBODYSKIN_SANITIZED=ON -DBODYSKIN_BUILD_BENCH=OFF -DBODYSKIN_TBBMALLOC=OFF \
    -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS="-fuse-ld=lld" \
    >/dev/null
}

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:check_initialization_order=1:strict_init_order=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
