#!/usr/bin/env bash
# Remake the bundled sample scan and its ground truth from the bundled body mesh.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
"$BUILD_DIR/bodyskin" simulate samples/mh_body_neutral.obj -o samples/neutral_scan.ply \
  --seed 1 --truth samples/neutral_truth.json
