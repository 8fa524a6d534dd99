#!/usr/bin/env bash
# Installs the Debian packages in scripts/deps-debian.txt that are missing, then
# configures and builds bundlekit in build/ (Release). Idempotent; quiet when
# there is nothing to do. Extra arguments go to the CMake configure step.
#   BUNDLE_BUILD_DIR   build folder (default: <repo>/build)
#   BUNDLE_JOBS        parallel build jobs (default: nproc)
#   BUNDLE_BUILD_TARGET  build only this target (default: everything)
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUNDLE_BUILD_DIR:-$repo/build}
jobs=${BUNDLE_JOBS:-$(nproc)}

missing=()
while read -r pkg; do
  pkg=${pkg%%#*}
  pkg=$(echo "$pkg" | xargs)
  [ -z "$pkg" ] && continue
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" ||
    missing+=("$pkg")
done < "$repo/scripts/deps-debian.txt"

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  log=$(mktemp)
  if ! { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
         $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
    tail -n 30 "$log" >&2
    echo "setup: apt-get failed (log above)" >&2
    exit 1
  fi
  rm -f "$log"
fi

mkdir -p "$build"
if [ ! -f "$build/CMakeCache.txt" ] || [ $# -gt 0 ]; then
  if ! cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >"$build/configure.log" 2>&1; then
    tail -n 40 "$build/configure.log" >&2
    echo "setup: cmake configure failed (full log: $build/configure.log)" >&2
    exit 1
  fi
fi
target=()
[ -n "${BUNDLE_BUILD_TARGET:-}" ] && target=(--target "$BUNDLE_BUILD_TARGET")
if ! cmake --build "$build" -j "$jobs" "${target[@]}" >"$build/build.log" 2>&1; then
  grep -E -B2 -A8 'error|Error' "$build/build.log" | head -n 80 >&2
  echo "setup: build failed (full log: $build/build.log)" >&2
  exit 1
fi
