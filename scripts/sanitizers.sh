#!/usr/bin/env bash
# The sanitizer + fuzz stage of CI: ONE clang build (build-asan) with
# -fsanitize=address,undefined on everything, libFuzzer coverage
# (-fsanitize=fuzzer-no-link) on the libraries and the fuzz targets of
# tests/fuzz; -O1, no debug info, no benchmarks. Runs the unit tests
# (ctest -LE regression, which includes each fuzzer over its seed corpus),
# then every fuzzer for a short time-boxed search (scripts/fuzz.sh).
#   BUNDLE_ASAN_BUILD_DIR  build folder (default: <repo>/build-asan)
#   BUNDLE_JOBS            parallel build jobs (default: nproc)
#   BUNDLE_FUZZ_SECONDS    seconds per fuzzer (default 15; 0 skips the search)
# Extra arguments go to ctest. Exit code: non-zero if anything failed.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUNDLE_ASAN_BUILD_DIR:-$repo/build-asan}
jobs=${BUNDLE_JOBS:-$(nproc)}
cxx=$(command -v clang++-14 || command -v clang++ || true)
if [ -z "$cxx" ]; then
  echo "sanitizers: clang++ not found (scripts/deps-debian.txt: clang-14)" >&2
  exit 1
fi

mkdir -p "$build"
start=$(date +%s)
if [ ! -f "$build/CMakeCache.txt" ]; then
  if ! cmake -S "$repo" -B "$build" -DCMAKE_CXX_COMPILER="$cxx" \
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1" \
      -DBUNDLE_SANITIZE=address,undefined -DBUNDLE_BUILD_FUZZERS=ON \
      -DBUNDLE_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1; then
    tail -n 40 "$build/configure.log" >&2
    echo "sanitizers: configure failed (full log: $build/configure.log)" >&2
    exit 1
  fi
fi
if ! cmake --build "$build" -j "$jobs" >"$build/build.log" 2>&1; then
  grep -E -B2 -A8 'error|Error' "$build/build.log" | head -n 80 >&2
  echo "sanitizers: build failed (full log: $build/build.log)" >&2
  exit 1
fi
echo "sanitizers: clang ASan+UBSan+fuzzer build took $(( $(date +%s) - start )) s"

# Leaks fail too; UBSan stops at the first report with a stack.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
(cd "$build" && ctest --output-on-failure -j "${BUNDLE_TEST_JOBS:-2}" -LE regression "$@")
if [ "${BUNDLE_FUZZ_SECONDS:-15}" != 0 ]; then
  "$repo/scripts/fuzz.sh" --build "$build" --seconds "${BUNDLE_FUZZ_SECONDS:-15}"
fi
