#!/usr/bin/env bash
# README command 1: install, build, and run the main job on the bundled sample.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
bash tools/build.sh
BUILD_DIR=${BUILD_DIR:-build}
mkdir -p out
# The bundled scan, as the scanner wrote it.
"$BUILD_DIR/bodyskin" info samples/neutral_scan.ply
# Convert it: the measured patch surface as exact B-spline STEP and IGES, Draco-compressed
# glTF and STL, and its report.
"$BUILD_DIR/bodyskin" reconstruct samples/neutral_scan.ply -o out/body.step -o out/body.igs \
  -o out/body.glb -o out/body.stl --report out/report.json -v
# Scan the bundled ground-truth body again with the virtual body-line scanner.
"$BUILD_DIR/bodyskin" simulate samples/mh_body_neutral.obj -o out/neutral_scan.ply \
  --seed 1 --truth out/neutral_truth.json
