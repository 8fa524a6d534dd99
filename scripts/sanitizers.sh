#!/usr/bin/env bash
# The sanitizer + fuzz stage of CI (scripts/test.sh runs it after the GCC
# stage). ONE clang build (build-asan/): -fsanitize=address,undefined on
# everything, libFuzzer coverage only on the libraries the fuzz targets
# exercise (BUNDLE_FUZZED_LIBRARIES in CMakeLists.txt) and the fuzz targets of
# tests/fuzz; no UBSan checks inside Eigen/Ceres/OpenCV headers
# (cmake/ubsan_ignorelist.txt says why); -O1, no debug info, no benchmarks,
# precompiled headers. Then every unit test (ctest -LE regression, which
# includes each fuzzer over its seed corpus) and a short time-boxed search with
# every fuzzer (scripts/fuzz.sh).
# No test is excluded; regression tests (label regression) are the GCC
# stage's: they measure accuracy of the optimised build, not memory safety.
#   BUNDLE_ASAN_BUILD_DIR  build folder (default: <repo>/build-asan)
#   BUNDLE_JOBS            parallel build jobs (default: nproc)
#   BUNDLE_TEST_JOBS       parallel tests (default 2)
#   BUNDLE_FUZZ_SECONDS    seconds per fuzzer (default 10; 0 skips the search)
# Extra arguments go to ctest. Exit code: non-zero if anything failed.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUNDLE_ASAN_BUILD_DIR:-$repo/build-asan}
jobs=${BUNDLE_JOBS:-$(nproc)}
fuzz_seconds=${BUNDLE_FUZZ_SECONDS:-10}
# shellcheck source=scripts/stage_times.sh
source "$repo/scripts/stage_times.sh"
[ -n "${_stage_log_owner:-}" ] && trap stage_report EXIT
cxx=$(command -v clang++-14 || command -v clang++ || true)
if [ -z "$cxx" ]; then
  echo "sanitizers: clang++ not found (scripts/deps-debian.txt: clang-14)" >&2
  exit 1
fi

build_asan() {
  mkdir -p "$build"
  if [ ! -f "$build/CMakeCache.txt" ]; then
    if ! cmake -S "$repo" -B "$build" -DCMAKE_CXX_COMPILER="$cxx" \
        -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g0" \
        -DBUNDLE_SANITIZE=address,undefined -DBUNDLE_BUILD_FUZZERS=ON \
        -DBUNDLE_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1; then
      tail -n 40 "$build/configure.log" >&2
      echo "sanitizers: configure failed (full log: $build/configure.log)" >&2
      return 1
    fi
  fi
  if ! cmake --build "$build" -j "$jobs" >"$build/build.log" 2>&1; then
    grep -E -B2 -A8 'error|Error' "$build/build.log" | head -n 80 >&2
    echo "sanitizers: build failed (full log: $build/build.log)" >&2
    return 1
  fi
}

# Leaks fail too; UBSan stops at the first report with a stack.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
run_asan_tests() {
  (cd "$build" && ctest --output-on-failure -j "${BUNDLE_TEST_JOBS:-2}" -LE regression "$@")
}

stage "clang ASan+UBSan build (build-asan/)" build_asan
stage "ASan+UBSan unit tests" run_asan_tests "$@"
if [ "$fuzz_seconds" != 0 ]; then
  stage "fuzz (${fuzz_seconds} s per fuzzer)" \
    "$repo/scripts/fuzz.sh" --build "$build" --seconds "$fuzz_seconds"
fi
