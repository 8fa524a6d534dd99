#!/usr/bin/env bash
# One task of the shard job array that scripts/slurm/reconstruct_array.sh
# submits: the frame and chunk stages of the chunks on line
# SLURM_ARRAY_TASK_ID + 1 of OUT/plan.txt ("A:B", from `bundlekit plan`),
# written to OUT/shards/A_B/{chunks.bin,shard.json}.
#   sbatch --array=I,... shard.sbatch BUNDLEKIT SEQUENCE OUT THREADS [ARGS...]
# ARGS go to `bundlekit reconstruct` (--config FILE, --set key=value, ...).
# A shard whose chunks.bin exists is reused, not run again: bundlekit writes
# it atomically, so it is either complete or absent, and a resubmission runs
# only the shards that failed. Exit status: bundlekit's (0 done or reused).
#SBATCH --ntasks=1
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: sbatch --array=I shard.sbatch BUNDLEKIT SEQUENCE OUT THREADS [ARGS...]" >&2
  exit 2
fi
bundlekit=$1 sequence=$2 out=$3 threads=$4
shift 4
task=${SLURM_ARRAY_TASK_ID:?"shard.sbatch runs as a job array task (sbatch --array)"}
range=$(sed -n "$((task + 1))p" "$out/plan.txt")
if ! [[ $range =~ ^[0-9]+:[0-9]+$ ]]; then
  echo "shard.sbatch: line $((task + 1)) of $out/plan.txt is '$range', not A:B" >&2
  exit 2
fi
shard=$out/shards/${range/:/_}
echo "shard $task: chunks $range of $sequence -> $shard" \
     "(job ${SLURM_ARRAY_JOB_ID:-?}_$task on $(hostname), $threads threads)"
if [ -s "$shard/chunks.bin" ]; then
  echo "shard $task: $shard/chunks.bin exists: reused"
  exit 0
fi
TIMEFORMAT="shard $task: %R s wall, %U s user, %S s sys"
time "$bundlekit" reconstruct "$sequence" "$@" --chunks "$range" \
  --out "$shard" --threads "$threads"
