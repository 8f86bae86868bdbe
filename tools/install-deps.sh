#!/usr/bin/env bash
# Install what bodyskin needs to build and test, from Debian 12's packages.
# Idempotent: when everything is present it changes nothing and asks no registry.
# Run as root (or with sudo available).
set -euo pipefail

packages=(
  # toolchain (Ninja: its one queue keeps both cores busy, where make waits for a
  # target's libraries before it compiles the target's own sources)
  cmake g++ make ninja-build
  # core and CLI
  libeigen3-dev libcli11-dev nlohmann-json3-dev
  # the PCD reader's binary_compressed (LZF)
  liblzf-dev
  # tools/make_scanner_meshes only (the test meshes' simplifier; never linked into bodyskin)
  libmeshoptimizer-dev
  # tools/evaluate_bodies only: CGAL's self-intersection test of the surface (header-only)
  libcgal-dev
  # tests and benchmarks, and the format check
  libgtest-dev libgmock-dev libbenchmark-dev clang-format
  # exporters: OpenCASCADE 7.6 (its CMake targets also link libtbb), tinygltf, Draco
  libocct-foundation-dev libocct-modeling-data-dev libocct-modeling-algorithms-dev
  libocct-data-exchange-dev libtbb-dev libtinygltf-dev libdraco-dev
  # the views (--views; exporters/render): OpenCASCADE's V3d viewer on Mesa's OpenGL, in an
  # Xvfb when there is no display
  libocct-visualization-dev libgl1-mesa-dri
  # readers of the written files in the tests: FreeCAD (freecadcmd), Node.js for the
  # Khronos glTF validator and Google's Draco decoder (npm ci, tests/exporters/js)
  freecad xvfb xauth
  # the report's JSON Schema (src/report/report.schema.json) checked by the C++ and Python
  # tests (tools/validate_report.py)
  python3-jsonschema
  # batch: xxHash for the scan hash resume keys on, GNU parallel for the multi-host route,
  # GNU time for peak memory in the benchmarks
  libxxhash-dev parallel time
  # reliability: libFuzzer and the sanitizers with clang
  clang libclang-rt-14-dev lld
)
# Node.js and npm: Debian's packages unless a Node.js with npm is already installed
# (e.g. from NodeSource, whose nodejs package conflicts with Debian's npm).
if ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "error: install-deps: run as root (missing: ${missing[*]})" >&2; exit 1; }
  SUDO="sudo"
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
