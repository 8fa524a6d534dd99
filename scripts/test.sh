#!/usr/bin/env bash
# The README's test command and CI's (.ci/run). Two stages:
#  1. scripts/setup.sh (installs what is missing, GCC Release build in build/),
#     the format check, then every test with CTest: unit and regression,
#     then scripts/slurm/selftest.sh (sharded reconstruct on a single-node
#     Slurm cluster; root only, else it prints a SKIP line).
#  2. scripts/sanitizers.sh: one clang build (build-asan/) with ASan + UBSan
#     (+ libFuzzer on the fuzzed libraries) that runs every unit test
#     (ctest -LE regression) and a time-boxed search with each fuzzer.
# Extra arguments go to the ctest of stage 1 (e.g. -L regression, -R tsdf/)
# and skip the Slurm self-test and stage 2. Prints each step's wall and CPU
# time at the end.
#   BUNDLE_SKIP_SANITIZERS=1   skip stage 2 (developers; CI runs it)
#   BUNDLE_SKIP_SLURM=1        skip the Slurm self-test (developers; CI runs it)
#   BUNDLE_BUILD_DIR           build folder of stage 1 (default <repo>/build)
#   BUNDLE_TEST_JOBS           parallel tests (default 2)
#   see scripts/sanitizers.sh for BUNDLE_ASAN_BUILD_DIR, BUNDLE_FUZZ_SECONDS
# Exit code: non-zero if anything failed.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUNDLE_BUILD_DIR:-$repo/build}
# shellcheck source=scripts/stage_times.sh
source "$repo/scripts/stage_times.sh"
trap stage_report EXIT

stage "setup + GCC build (build/)" "$repo/scripts/setup.sh"
stage "format check" "$repo/scripts/check_format.sh"
run_tests() { (cd "$build" && ctest --output-on-failure -j "${BUNDLE_TEST_JOBS:-2}" "$@"); }
stage "GCC tests (unit + regression)" run_tests "$@"
if [ $# -gt 0 ] || [ "${BUNDLE_SKIP_SLURM:-0}" = 1 ]; then
  echo "SKIP: slurm selftest: $([ $# -gt 0 ] && echo "ctest arguments given" ||
    echo "BUNDLE_SKIP_SLURM=1") (run scripts/slurm/selftest.sh alone)"
else
  stage "Slurm self-test (scripts/slurm)" "$repo/scripts/slurm/selftest.sh" \
    "$build/bundlekit"
fi
if [ "${BUNDLE_SKIP_SANITIZERS:-0}" != 1 ] && [ $# -eq 0 ]; then
  "$repo/scripts/sanitizers.sh"
fi
