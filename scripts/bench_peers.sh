#!/usr/bin/env bash
# Side-by-side peer benchmark (issue 15): Open3D's own reconstruction system
# (Debian python3-open3d, examples/reconstruction_system, its default config)
# and bundlekit on the same TUM-layout sequence; one table of ATE, RPE, mesh
# accuracy/completeness (where SEQUENCE/gt_mesh.ply exists), wall and CPU
# time and peak RSS. Installs python3-open3d, python3-joblib (and the
# python3-opencv, python3-matplotlib their pose estimation imports) if missing.
#   scripts/bench_peers.sh SEQUENCE... --out DIR [bench_peers.py options]
#   scripts/bench_peers.sh --handheld-synth FRAMES --out DIR [options]
# The second form first renders the three hand-held synthetic sequences of
# the accuracy benchmark into DIR/sequences (room loop, desk sweep and the
# rotation-heavy swing, `bundlekit synth --speed handheld`, Kinect noise,
# 640x480, FRAMES frames each) and runs both systems on each.
# Run it on an idle machine for timings that mean something.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
missing=()
# python3-opencv and python3-matplotlib: their opencv_pose_estimation.py (the
# keyframe pose guesses of make_fragments) imports both; without cv2 Open3D
# silently falls back to identity initialisation.
for pkg in python3-open3d python3-joblib python3-opencv python3-matplotlib; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" ||
    missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "bench_peers: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq \
    --no-install-recommends "${missing[@]}" >/dev/null
fi
bundlekit=$repo/build/bundlekit
if [ "${1:-}" = --handheld-synth ]; then
  frames=${2:?--handheld-synth needs a frame count}
  shift 2
  out=
  for ((i = 1; i <= $#; i++)); do
    [ "${!i}" = --out ] && { j=$((i + 1)); out=${!j}; }
  done
  [ -n "$out" ] || { echo "bench_peers.sh: --out DIR is required" >&2; exit 2; }
  sequences=()
  for trajectory in loop sweep fast; do
    seq=$out/sequences/handheld_$trajectory
    if [ ! -s "$seq/groundtruth.txt" ]; then
      "$bundlekit" synth --out "$seq" --trajectory "$trajectory" \
        --speed handheld --frames "$frames" --quiet
    fi
    sequences+=("$seq")
  done
  set -- "${sequences[@]}" "$@"
fi
# Debian's interpreter: python3-open3d installs for it, not for a pyenv/venv one.
exec /usr/bin/python3 "$repo/scripts/bench_peers.py" --bundlekit "$bundlekit" "$@"
