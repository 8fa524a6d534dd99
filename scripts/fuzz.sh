#!/usr/bin/env bash
# Time-boxed libFuzzer search with every fuzzer of tests/fuzz, built by
# scripts/sanitizers.sh. New inputs go to a scratch corpus (the repo's
# tests/fuzz/corpus/<name>/ seeds are read, never written); a crash leaves
# its input in <build>/fuzz/artifacts/ and fails the script: fix the reader
# and add the input to the seed corpus as a regression case.
#   scripts/fuzz.sh [--build build-asan] [--seconds 15] [NAME ...]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$repo/build-asan
seconds=15
names=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    -h|--help) sed -n 2,8p "$0"; exit 0 ;;
    *) names+=("$1"); shift ;;
  esac
done
if [ ${#names[@]} -eq 0 ]; then
  for dir in "$repo"/tests/fuzz/corpus/*/; do names+=("$(basename "$dir")"); done
fi
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
artifacts=$build/fuzz/artifacts
mkdir -p "$artifacts"
failed=()
for name in "${names[@]}"; do
  fuzzer=$build/fuzz/${name}_fuzzer
  [ -x "$fuzzer" ] || { echo "fuzz: no $fuzzer (run scripts/sanitizers.sh)" >&2; exit 1; }
  scratch=$(mktemp -d)
  log=$build/fuzz/$name.log
  if "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -max_len=4096 -print_final_stats=1 -artifact_prefix="$artifacts/$name-" \
      "$scratch" "$repo/tests/fuzz/corpus/$name" >"$log" 2>&1; then
    echo "fuzz: $name: $(grep -m1 -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$') runs in ${seconds} s, no crash"
  else
    failed+=("$name")
    grep -E -A30 '^==[0-9]+==ERROR|runtime error|deadly signal|Test unit written' "$log" | head -n 60 >&2
    echo "fuzz: $name FAILED (log: $log)" >&2
  fi
  rm -rf "$scratch"
done
[ ${#failed[@]} -eq 0 ] || { echo "fuzz: failed: ${failed[*]}" >&2; exit 1; }
