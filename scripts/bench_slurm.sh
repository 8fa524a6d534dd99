#!/usr/bin/env bash
# Sharded vs one-process reconstruction on a single-node Slurm cluster
# started on this machine (scripts/slurm/local_cluster.sh; root, installs
# slurm-wlm and munge if missing). Renders a synthetic sequence, then, one
# after the other so that neither slows the other:
#   1. `bundlekit reconstruct` as one process with --threads 2;
#   2. the same through scripts/slurm/reconstruct_array.sh: K shards of one
#      thread each (the node's 2 CPUs run two at a time), then the merge job
#      with 2 threads.
# Prints one table: wall time, CPU time (user + sys; for the sharded run the
# sum over the shard and merge jobs, from their logs) and peak RSS, and
# checks that trajectory.txt and mesh.ply are the same bytes.
# usage: scripts/bench_slurm.sh [--frames N] [--shards K] [--camera C]
#                               [--keep DIR] [--bundlekit PATH]
#   --frames N    frames of the synthetic sequence (default 3000)
#   --shards K    shards (default 4)
#   --camera C    camera preset or YAML of `bundlekit synth` (default
#                 primesense_default, 640x480)
#   --keep DIR    copy the sequence-free outputs (logs, reports) to DIR
# Run it on an idle machine: the figures are wall times.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
bundlekit=$here/../build/bundlekit
frames=3000
num_shards=4
camera=primesense_default
keep=
while [ $# -gt 0 ]; do
  case $1 in
    --frames) frames=${2:?}; shift 2 ;;
    --shards) num_shards=${2:?}; shift 2 ;;
    --camera) camera=${2:?}; shift 2 ;;
    --keep) keep=${2:?}; shift 2 ;;
    --bundlekit) bundlekit=${2:?}; shift 2 ;;
    *) echo "bench_slurm.sh: unknown argument $1 (see the head of $0)" >&2; exit 2 ;;
  esac
done
[ -x "$bundlekit" ] || { echo "bench_slurm.sh: no bundlekit at $bundlekit" >&2; exit 2; }
bundlekit=$(realpath "$bundlekit")
[ ! -f "$camera" ] || camera=$(realpath "$camera")
timeout=$((frames * 5 + 600))  # wait_jobs: generous, a few frames/s at worst

say() { echo "bench_slurm: $*" >&2; }
skip() { echo "SKIP: bench_slurm: $*"; exit 0; }
who=bench_slurm
# shellcheck source=slurm/local_cluster.sh
source "$here/slurm/local_cluster.sh"
start_local_cluster

say "rendering $frames frames ($camera)"
"$bundlekit" synth --out "$tmp/seq" --frames "$frames" --camera "$camera" \
  --no-mesh --quiet || fail "bundlekit synth failed"
args=(--camera "$tmp/seq/camera.yaml")

say "one process, --threads 2"
/usr/bin/time -f "%e %U %S %M" -o "$tmp/one.time" "$bundlekit" reconstruct \
  "$tmp/seq" "${args[@]}" --out "$tmp/one" --threads 2 --quiet ||
  fail "the one-process reconstruct failed"
read -r one_wall one_user one_sys one_rss <"$tmp/one.time"

say "$num_shards shards of 1 thread, merge with 2 threads"
t0=$(date +%s.%N)
ids=$("$here/slurm/reconstruct_array.sh" --bundlekit "$bundlekit" \
        --shards "$num_shards" --threads 1 --merge-threads 2 \
        "$tmp/seq" "$tmp/sharded" -- "${args[@]}") ||
  fail "reconstruct_array.sh failed"
read -r array_id merge_id <<<"$ids"
submitted+=("$array_id" "$merge_id")
wait_jobs "$array_id" "$merge_id"
t1=$(date +%s.%N)
for f in trajectory.txt mesh.ply; do
  cmp -s "$tmp/one/$f" "$tmp/sharded/$f" ||
    fail "$f of the sharded run differs from the one-process run"
done

# "shard 2: 51.3 s wall, 50.1 s user, 0.8 s sys" / "merge: ..." (bash time)
sum_cpu() {
  cat "$@" | awk '/: [0-9.]+ s wall, [0-9.]+ s user, [0-9.]+ s sys/ {
    for (i = 1; i <= NF; i++) if ($(i + 1) == "s" && ($(i + 2) == "user," ||
        $(i + 2) == "sys")) cpu += $i
  } END { printf "%.1f", cpu }'
}
max_wall() {
  cat "$@" | awk '/ s wall,/ { for (i = 1; i <= NF; i++)
    if ($(i + 2) == "wall,") w = ($i > w ? $i : w) } END { printf "%.1f", w }'
}
shard_cpu=$(sum_cpu "$tmp"/sharded/logs/shard-*.log)
merge_cpu=$(sum_cpu "$tmp"/sharded/logs/merge.*.log)
shard_wall=$(max_wall "$tmp"/sharded/logs/shard-*.log)
merge_wall=$(max_wall "$tmp"/sharded/logs/merge.*.log)
sharded_wall=$(echo "$t1 - $t0" | bc)
one_cpu=$(echo "$one_user + $one_sys" | bc)
total_cpu=$(echo "$shard_cpu + $merge_cpu" | bc)

echo "sequence: $frames synthetic frames ($camera), $num_shards shards," \
     "node of 2 CPUs; results byte-identical"
echo "| run | wall s | CPU s (user+sys) | CPU vs one process |"
echo "|---|---|---|---|"
printf '| one process, 2 threads | %.1f | %.1f | 1.00 |\n' "$one_wall" "$one_cpu"
printf '| %d shards (1 thread each; longest shard %.1f s) + merge (2 threads, %.1f s) | %.1f | %.1f (shards %.1f, merge %.1f) | %.2f |\n' \
  "$num_shards" "$shard_wall" "$merge_wall" "$sharded_wall" "$total_cpu" \
  "$shard_cpu" "$merge_cpu" "$(echo "$total_cpu / $one_cpu" | bc -l)"
echo "one-process peak RSS: $((one_rss / 1024)) MB"
if [ -n "$keep" ]; then
  mkdir -p "$keep"
  cp -r "$tmp/sharded/logs" "$keep/"
  cp "$tmp/one/report.json" "$keep/one_report.json"
  cp "$tmp/sharded/report.json" "$keep/sharded_report.json"
fi
