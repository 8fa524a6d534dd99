#!/usr/bin/env bash
# Sets everything up (scripts/setup.sh), then runs the main job on the built-in
# synthetic scene: `bundlekit reconstruct` (no SEQUENCE) into out/demo/, and
# evaluates the trajectory against the scene's exact ground truth.
#   scripts/demo.sh [extra reconstruct options, e.g. --set synth.frames=120]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUNDLE_BUILD_DIR:-$repo/build}
out=${BUNDLE_DEMO_OUT:-$repo/out/demo}
# Only the binary: the tests are scripts/test.sh's.
BUNDLE_BUILD_TARGET=${BUNDLE_BUILD_TARGET:-bundlekit} "$repo/scripts/setup.sh"
mkdir -p "$out"
"$build/bundlekit" reconstruct --out "$out" "$@"
echo
echo "demo: wrote $out/trajectory.txt, $out/mesh.ply, $out/report.json"
