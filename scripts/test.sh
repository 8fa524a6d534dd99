#!/usr/bin/env bash
# Sets everything up (scripts/setup.sh), checks formatting, then runs the unit
# and regression tests with CTest. Extra arguments go to ctest (e.g. -L regression,
# -R tsdf/). Exit code: non-zero if anything failed.
# Optional second stage: scripts/sanitizers.sh, one clang build with
# ASan + UBSan + libFuzzer that runs the unit tests and a short fuzz search.
# It runs with BUNDLE_SANITIZERS=1 and no ctest arguments. It is not yet part
# of CI: a second full build does not fit CI's time budget on 2 cores.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUNDLE_BUILD_DIR:-$repo/build}
"$repo/scripts/setup.sh"
"$repo/scripts/check_format.sh"
cd "$build"
ctest --output-on-failure -j "${BUNDLE_TEST_JOBS:-2}" "$@"
if [ "${BUNDLE_SANITIZERS:-0}" = 1 ] && [ $# -eq 0 ]; then
  "$repo/scripts/sanitizers.sh"
fi
