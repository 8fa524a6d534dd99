#!/usr/bin/env bash
# The dependent job that scripts/slurm/reconstruct_array.sh submits after the
# shard array (--dependency=afterok:ARRAY): the global stage, refinement and
# fusion from the shards of every line of OUT/plan.txt, written to
# OUT/{trajectory.txt,mesh.ply,report.json,report.html}.
#   sbatch merge.sbatch BUNDLEKIT SEQUENCE OUT THREADS [ARGS...]
# ARGS go to `bundlekit reconstruct`, the same as the shards'. A missing,
# duplicated or mismatched shard is bundlekit's exit 2, naming the shard, and
# nothing of OUT is written.
#SBATCH --ntasks=1
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: sbatch merge.sbatch BUNDLEKIT SEQUENCE OUT THREADS [ARGS...]" >&2
  exit 2
fi
bundlekit=$1 sequence=$2 out=$3 threads=$4
shift 4
shards=()
while IFS= read -r range; do
  shards+=("$out/shards/${range/:/_}")
done <"$out/plan.txt"
echo "merge: ${#shards[@]} shards of $sequence -> $out" \
     "(job ${SLURM_JOB_ID:-?} on $(hostname), $threads threads)"
TIMEFORMAT="merge: %R s wall, %U s user, %S s sys"
time "$bundlekit" reconstruct "$sequence" "$@" --from-shards "${shards[@]}" \
  --out "$out" --threads "$threads"
