#!/usr/bin/env bash
# The test suite under AddressSanitizer (with LeakSanitizer) and
# UndefinedBehaviorSanitizer: configure ${BUILD_DIR:-build-asan} (RelWithDebInfo,
# no benchmarks), build, run ctest. The bodyskin CLI the tests call is built
# with the sanitizers too, so the CLI and corpus tests check it as well.
#
# Left out (ctest -E), as they only run third-party programs on our output and
# run in the normal build: FreeCadImport.* and freecad_plugin_* (freecadcmd),
# gltf_node_check (the Khronos validator under node), clang_format. OCCT and FreeCAD are
# not built with the sanitizers; tests/sanitizers/lsan.supp silences leaks whose
# frames are OCCT's only.
#
#   CXX=clang++ tools/run-sanitizers.sh      (default: the system g++)
#   SANITIZER_TESTS_EXCLUDE=regex            replaces the default exclusion
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-asan}
# The sample body's STEP/IGES read-backs (SampleBody.Step*, SampleBody.Iges*) are left out
# too: a minute each in the normal build, nearly all of it in OCCT's own writers and
# readers, which are not instrumented; the builder itself runs under the sanitizers in
# the test-surface cases (BuildSolid.*, WriteStep.*, WriteIges.*).
EXCLUDE=${SANITIZER_TESTS_EXCLUDE:-^FreeCadImport\.|^freecad_plugin_|^gltf_node_check$|^clang_format$|^SampleBody\.(Step|Iges)}

cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBODYSKIN_BUILD_BENCH=OFF -DBODYSKIN_TBBMALLOC=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
  >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"

export ASAN_OPTIONS=detect_leaks=1:check_initialization_order=1:strict_init_order=1
export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
ctest --test-dir "$BUILD_DIR" -E "$EXCLUDE" --output-on-failure -j"$(nproc)" --timeout 1500
