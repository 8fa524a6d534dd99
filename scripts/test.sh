#!/usr/bin/env bash
# The README's test command and CI's (.ci/run). Two stages; every test runs
# once:
#  1. scripts/setup.sh (installs what is missing, GCC Release build in build/
#     of bundlekit and the regression tests), the format check, the
#     regression tests (ctest -L regression: accuracy against ground truth,
#     which needs the optimised build), then scripts/slurm/selftest.sh
#     (sharded reconstruct on a single-node Slurm cluster; root only, else it
#     prints a SKIP line).
#  2. scripts/sanitizers.sh: one clang build (build-asan/) with ASan + UBSan
#     (+ libFuzzer on the fuzzed libraries) that runs every unit test
#     (ctest -LE regression) and a time-boxed search with each fuzzer.
# Running the unit tests in the GCC build too would double the CI's time on
# two cores (their build and run are about 1000 CPU seconds) for no test
# the sanitized build does not run.
# Extra arguments build everything in build/ and go to the ctest of stage 1
# (e.g. -R tsdf/, -LE regression), skipping the Slurm self-test and stage 2;
# BUNDLE_SKIP_SANITIZERS=1 also builds everything and runs every test there.
# Prints each step's wall and CPU time at the end.
#   BUNDLE_SKIP_SANITIZERS=1   skip stage 2, all tests in stage 1 (developers)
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

# The unit tests run in stage 2 unless it is skipped.
regression_only=0
[ $# -eq 0 ] && [ "${BUNDLE_SKIP_SANITIZERS:-0}" != 1 ] && regression_only=1
if [ $regression_only = 1 ]; then
  stage "setup + GCC build (build/: bundlekit, regression tests)" \
    env BUNDLE_BUILD_TARGET=bundle_regression_tests "$repo/scripts/setup.sh"
else
  stage "setup + GCC build (build/)" "$repo/scripts/setup.sh"
fi
stage "format check" "$repo/scripts/check_format.sh"
run_tests() { (cd "$build" && ctest --output-on-failure -j "${BUNDLE_TEST_JOBS:-2}" "$@"); }
if [ $regression_only = 1 ]; then
  stage "GCC regression tests" run_tests -L regression
else
  stage "GCC tests (ctest $*)" run_tests "$@"
fi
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
