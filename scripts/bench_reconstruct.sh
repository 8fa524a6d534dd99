#!/usr/bin/env bash
# End-to-end benchmark of `bundlekit reconstruct`: one line per run with
# sequence, frames, wall s, fps, CPU s (user + sys; wall time is only
# meaningful on an idle machine, CPU time also on a shared one), peak RSS
# (MB, /usr/bin/time -v or the shell's getrusage via python3), ATE RMSE (cm,
# from report.json), busy = CPU / (wall x threads), the share of the cores
# the run kept busy. --stages adds a line per run with each stage's wall
# milliseconds per frame (report.json's times), e.g. to see whether the
# global level and the refinement grow linearly with the sequence.
#
#   scripts/bench_reconstruct.sh [--bin build/bundlekit] [--threads N]
#       [--stages] [--set key=value ...] [SEQUENCE|synthetic ...]
# Default runs: the built-in synthetic scene and ../shared/data/tum_fr1_xyz_300
# when present.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${here}/build/bundlekit"
threads=2
stages=0
sets=()
sequences=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --stages) stages=1; shift ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n 2,14p "$0"; exit 0 ;;
    *) sequences+=("$1"); shift ;;
  esac
done
if [[ ${#sequences[@]} -eq 0 ]]; then
  sequences=(synthetic)
  shared="${BUNDLE_SHARED_DATA:-${here}/../shared/data}"
  [[ -d "${shared}/tum_fr1_xyz_300" ]] && sequences+=("${shared}/tum_fr1_xyz_300")
fi
[[ -x "${bin}" ]] || { echo "bench_reconstruct: no binary at ${bin} (--bin)" >&2; exit 2; }
printf '%-28s %7s %8s %7s %8s %5s %10s %8s\n' sequence frames wall_s fps cpu_s busy peak_rss_mb ate_cm
for seq in "${sequences[@]}"; do
  out="$(mktemp -d)"
  args=(reconstruct --out "${out}" --threads "${threads}" --quiet "${sets[@]}")
  [[ "${seq}" != synthetic ]] && args=(reconstruct "${seq}" --out "${out}" --threads "${threads}" --quiet "${sets[@]}")
  start=$(date +%s.%N)
  if [[ -x /usr/bin/time ]]; then
    /usr/bin/time -v -o "${out}/time.txt" "${bin}" "${args[@]}" > "${out}/log.txt" 2>&1 || { echo "${seq}: failed (see ${out}/log.txt)"; continue; }
    rss_kb=$(awk -F: '/Maximum resident set size/ {gsub(/ /,"",$2); print $2}' "${out}/time.txt")
    cpu_s=$(awk -F: '/User time|System time/ {s += $2} END {print s}' "${out}/time.txt")
  else
    read -r rss_kb cpu_s < <(python3 - "${bin}" "${args[@]}" <<'PY'
import resource, subprocess, sys
subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
usage = resource.getrusage(resource.RUSAGE_CHILDREN)
print(usage.ru_maxrss, usage.ru_utime + usage.ru_stime)
PY
) || { echo "${seq}: failed"; continue; }
  fi
  end=$(date +%s.%N)
  python3 - "${out}/report.json" "$(basename "${seq}")" "${start}" "${end}" "${rss_kb}" "${cpu_s}" "${threads}" "${stages}" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
wall = float(sys.argv[4]) - float(sys.argv[3])
frames = report["frames"]
cpu = float(sys.argv[6])
ate = report.get("evaluation", {}).get("ate", {}).get("rmse")
ate_text = "%.2f" % (100 * ate) if ate is not None else "n/a"
print("%-28s %7d %8.1f %7.2f %8.1f %5.2f %10.0f %8s" % (sys.argv[2], frames, wall, frames / wall,
      cpu, cpu / (wall * int(sys.argv[7])), float(sys.argv[5]) / 1024, ate_text))
if sys.argv[8] == "1":
    times = report.get("times", {})
    print("  ms/frame: " + " ".join("%s %.2f" % (k[:-2] if k.endswith("_s") else k, 1e3 * v / frames)
                                    for k, v in times.items()))
PY
  rm -rf "${out}"
done
