#!/usr/bin/env bash
# README command 2: install, build, and run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
npm ci --prefix tests/exporters/gltf/js --no-audit --no-fund  # gltf_node_check's validator and draco3d
bash tools/build.sh
BUILD_DIR=${BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)"
# The unit tests again under AddressSanitizer and UndefinedBehaviorSanitizer (build-asan),
# then every fuzz target for a bounded time (build-fuzz); either fails the run.
bash tools/run-sanitizers.sh
FUZZ_SECONDS="${FUZZ_SECONDS:-15}" bash tools/run-fuzz.sh
