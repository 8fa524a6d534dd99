#!/usr/bin/env bash
# Peak memory of `bundlekit reconstruct` on long synthetic sequences: one line
# per length with frames, wall and CPU (user+sys) seconds, peak RSS (MB, from
# /usr/bin/time -v), and from report.json the refinement's wall seconds and
# size (sparse correspondences, dense pairs), the TSDF size (blocks, MB) and
# the mesh size. Memory should grow with the observed surface and the number of
# keypoints, not with frames x image size.
#
#   scripts/bench_memory.sh [--bin build/bundlekit] [--threads N]
#       [--set key=value ...] [N ...]            (default N: 300 1000 3000)
# The built-in synthetic scene (room, loop, Kinect noise; 640x480) is
# rendered on the fly, so no image is written to disk. Output folders go to
# $BUNDLE_BENCH_DIR (default: a temp folder, removed at the end).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${here}/build/bundlekit"
threads=2
sets=()
lengths=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n 2,13p "$0"; exit 0 ;;
    *) lengths+=("$1"); shift ;;
  esac
done
[[ ${#lengths[@]} -eq 0 ]] && lengths=(300 1000 3000)
[[ -x "${bin}" ]] || { echo "bench_memory: no binary at ${bin} (--bin)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "bench_memory: needs /usr/bin/time (Debian package time)" >&2; exit 2; }
work="${BUNDLE_BENCH_DIR:-}"
if [[ -z "${work}" ]]; then
  work=$(mktemp -d)
  trap 'rm -rf "${work}"' EXIT
fi

printf '%-7s %9s %9s %10s %9s %10s %7s %12s %10s %10s %s\n' frames wall_s cpu_s \
  peak_rss_mb refine_s ref_sparse ref_dense tsdf_blocks tsdf_mb mesh_faces invalid
for n in "${lengths[@]}"; do
  out="${work}/n${n}"
  log="${work}/n${n}.time"
  if ! /usr/bin/time -v "${bin}" reconstruct --out "${out}" --frames "${n}" \
      --threads "${threads}" --quiet "${sets[@]}" >"${work}/n${n}.log" 2>"${log}"; then
    echo "bench_memory: reconstruct of ${n} frames failed:" >&2
    tail -n 20 "${log}" >&2
    exit 1
  fi
  read -r wall cpu rss < <(python3 - "${log}" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
def num(key):
    m = re.search(re.escape(key) + r":\s*([0-9.:]+)", text)
    return m.group(1) if m else "0"
wall = num("Elapsed (wall clock) time (h:mm:ss or m:ss)")
secs = 0.0
for part in wall.split(":"):
    secs = secs * 60 + float(part)
cpu = float(num("User time (seconds)")) + float(num("System time (seconds)"))
print(f"{secs:.1f} {cpu:.1f} {int(num('Maximum resident set size (kbytes)')) / 1024:.0f}")
PY
)
  read -r refine_s ref_sparse ref_dense blocks tsdf_mb faces invalid < <(python3 - "${out}/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
f = r.get("fusion", {})
ref = r.get("refine", {})
print(f"{r.get('times', {}).get('refine_s', 0):.1f}",
      ref.get("sparse_correspondences", 0), ref.get("dense_pairs", 0),
      f.get("blocks", 0), f"{f.get('bytes', 0) / 2**20:.0f}", f.get("faces", 0),
      r.get("invalid_frames", 0))
PY
)
  printf '%-7s %9s %9s %10s %9s %10s %7s %12s %10s %10s %s\n' "${n}" "${wall}" "${cpu}" \
    "${rss}" "${refine_s}" "${ref_sparse}" "${ref_dense}" "${blocks}" "${tsdf_mb}" \
    "${faces}" "${invalid}"
done
