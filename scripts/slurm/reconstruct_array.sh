#!/usr/bin/env bash
# Submits the sharded reconstruction of one sequence to Slurm:
#   1. `bundlekit plan` splits its chunks into shards, saved as OUT/plan.txt;
#   2. a job array, one task per shard whose OUT/shards/A_B/chunks.bin is
#      missing (scripts/slurm/shard.sbatch: reconstruct --chunks A:B);
#   3. a job that depends on it (--dependency=afterok, killed if a shard
#      fails) and runs reconstruct --from-shards into OUT
#      (scripts/slurm/merge.sbatch).
# Logs: OUT/logs/shard-<line>.<array job>.log, OUT/logs/merge.<job>.log.
# Resubmitting the same command after a failure runs only the shards that
# are missing (finished ones are reused) and the merge; a sequence whose
# OUT/report.json exists and whose shards are all there is skipped. The
# ids of a submission are kept in OUT/jobs.txt; submitting again while any
# of them is still queued or running is refused (exit 2) rather than
# running the same shards twice.
#
# usage: reconstruct_array.sh [OPTIONS] SEQUENCE OUT [-- ARGS...]
#   --bundlekit PATH      binary, on a path every node sees (env BUNDLEKIT;
#                         default: build/bundlekit of this checkout if
#                         built, else bundlekit on PATH)
#   --shards N            number of shards (env BUNDLE_SLURM_SHARDS; default 4)
#   --chunks-per-shard K  instead of --shards
#   --threads T           threads = --cpus-per-task of each job
#                         (env BUNDLE_SLURM_THREADS; default 4)
#   --merge-threads T     threads of the merge job (default: --threads); it
#                         runs alone after the shards, so it may take more
#   --config FILE         bundlekit YAML config
#   --max-running K       at most K shards run at once (--array=...%K)
#   --sbatch ARG          extra sbatch argument for every job, repeatable
#                         (--sbatch=--partition=cpu --sbatch=--time=2:00:00);
#                         sbatch's own SBATCH_* variables work too
#   --force               run the merge even when OUT/report.json exists
#   --dry-run             print the sbatch commands instead of running them
#                         (and write nothing)
#   ARGS                  more arguments of both `bundlekit plan` and
#                         `bundlekit reconstruct` (--set key=value,
#                         --frames N, --camera C, --format F)
# stdout: one line "ARRAY_JOB_ID MERGE_JOB_ID" ("-" for a job not
# submitted); the rest goes to stderr. Exit status: 0 submitted (or
# nothing to do), 1 sbatch or plan failed, 2 bad usage.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)

usage() {
  awk '/^# usage:/ { on = 1 } on && !/^#/ { exit } on { sub(/^# ?/, ""); print }' \
    "${BASH_SOURCE[0]}" >&2
  exit "${1:-2}"
}
die() { echo "reconstruct_array.sh: $*" >&2; exit 2; }

bundlekit=${BUNDLEKIT:-}
shards=${BUNDLE_SLURM_SHARDS:-4}
chunks_per_shard=
threads=${BUNDLE_SLURM_THREADS:-4}
merge_threads=
config=
max_running=
force=0
dry_run=0
sbatch_args=()
positional=()
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --bundlekit) bundlekit=${2:?--bundlekit needs a path}; shift 2 ;;
    --bundlekit=*) bundlekit=${1#*=}; shift ;;
    --shards) shards=${2:?--shards needs N}; shift 2 ;;
    --shards=*) shards=${1#*=}; shift ;;
    --chunks-per-shard) chunks_per_shard=${2:?--chunks-per-shard needs K}; shift 2 ;;
    --chunks-per-shard=*) chunks_per_shard=${1#*=}; shift ;;
    --threads) threads=${2:?--threads needs T}; shift 2 ;;
    --threads=*) threads=${1#*=}; shift ;;
    --merge-threads) merge_threads=${2:?--merge-threads needs T}; shift 2 ;;
    --merge-threads=*) merge_threads=${1#*=}; shift ;;
    --config) config=${2:?--config needs a file}; shift 2 ;;
    --config=*) config=${1#*=}; shift ;;
    --max-running) max_running=${2:?--max-running needs K}; shift 2 ;;
    --max-running=*) max_running=${1#*=}; shift ;;
    --sbatch) sbatch_args+=("${2:?--sbatch needs an argument}"); shift 2 ;;
    --sbatch=*) sbatch_args+=("${1#*=}"); shift ;;
    --force) force=1; shift ;;
    --dry-run) dry_run=1; shift ;;
    -h|--help) usage 0 ;;
    --) shift; extra=("$@"); break ;;
    -*) die "unknown option $1 (--help lists them)" ;;
    *) positional+=("$1"); shift ;;
  esac
done
[ ${#positional[@]} -eq 2 ] || usage
is_count() { [[ $1 =~ ^[1-9][0-9]*$ ]]; }
is_count "$threads" || die "--threads = '$threads'; must be an integer >= 1"
merge_threads=${merge_threads:-$threads}
is_count "$merge_threads" ||
  die "--merge-threads = '$merge_threads'; must be an integer >= 1"
if [ -n "$chunks_per_shard" ]; then
  is_count "$chunks_per_shard" ||
    die "--chunks-per-shard = '$chunks_per_shard'; must be an integer >= 1"
  split=(--chunks-per-shard "$chunks_per_shard")
else
  is_count "$shards" || die "--shards = '$shards'; must be an integer >= 1"
  split=(--shards "$shards")
fi
[ -z "$max_running" ] || is_count "$max_running" ||
  die "--max-running = '$max_running'; must be an integer >= 1"

# Jobs run elsewhere, later: every path they get is absolute.
[ -e "${positional[0]}" ] || die "no sequence ${positional[0]}"
sequence=$(realpath "${positional[0]}")
if [ -z "$bundlekit" ]; then
  if [ -x "$repo/build/bundlekit" ]; then
    bundlekit=$repo/build/bundlekit
  else
    bundlekit=$(command -v bundlekit) ||
      die "no bundlekit: build it, put it on PATH or give --bundlekit PATH"
  fi
fi
[ -x "$bundlekit" ] || die "--bundlekit $bundlekit is not an executable"
bundlekit=$(realpath "$bundlekit")
if [ -n "$config" ]; then
  [ -f "$config" ] || die "--config $config: no such file"
  extra=(--config "$(realpath "$config")" "${extra[@]}")
fi

out=$(realpath -m "${positional[1]}")

# The plan: its lines are the array's tasks. A folder planned differently
# before holds shards of other ranges, which the merge would reject.
plan=$(mktemp)
trap 'rm -f "$plan"' EXIT
if ! "$bundlekit" plan "$sequence" "${split[@]}" "${extra[@]}" >"$plan"; then
  echo "reconstruct_array.sh: bundlekit plan $sequence failed" >&2
  exit 1
fi
if [ -f "$out/plan.txt" ] && ! cmp -s "$plan" "$out/plan.txt"; then
  die "$out/plan.txt holds another plan ($(paste -sd' ' "$out/plan.txt")" \
      "vs $(paste -sd' ' "$plan")): resubmit with the same shards, config" \
      "and arguments, or use another OUT"
fi
# A submission still in the queue owns OUT: a second one would run its
# shards again beside it.
if [ -s "$out/jobs.txt" ] && command -v squeue >/dev/null; then
  queued=$(squeue -h -j "$(tr ' ' '\n' <"$out/jobs.txt" | grep -v '^-$' |
                          paste -sd,)" -o '%i %T' 2>/dev/null || true)
  [ -z "$queued" ] ||
    die "$out is being reconstructed by jobs still in the queue" \
        "($(echo "$queued" | paste -sd';' | sed 's/;/; /g')): wait for them" \
        "or scancel $(cat "$out/jobs.txt" | tr -d '-'), then resubmit"
fi
if [ "$dry_run" = 0 ]; then
  mkdir -p "$out/logs" "$out/shards"
  cp "$plan" "$out/plan.txt"
fi

# Array indices (plan lines from 0) of the shards still to run, as ranges
# ("0-2,5"), and a count of the plan's lines.
missing=
num_shards=0
while IFS= read -r range; do
  [ -s "$out/shards/${range/:/_}/chunks.bin" ] || missing+="$num_shards "
  num_shards=$((num_shards + 1))
done <"$plan"
missing=$(echo "$missing" | tr ' ' '\n' | awk 'NF == 0 { next }
    n && $1 == b + 1 { b = $1; next }
    n { printf "%s%s,", a, (a == b ? "" : "-" b) }
    { a = b = $1; n++ }
    END { if (n) printf "%s%s\n", a, (a == b ? "" : "-" b) }')
name=$(basename "$out")

run_sbatch() {
  if [ "$dry_run" = 1 ]; then
    printf '%q ' sbatch "$@" >&2
    echo >&2
    echo "DRYRUN$RANDOM"
  else
    sbatch --parsable "$@" | cut -d';' -f1
  fi
}
job_args=("$bundlekit" "$sequence" "$out")

array_id=-
dependency=()
if [ -n "$missing" ]; then
  echo "reconstruct_array.sh: $name: shards $missing of $num_shards to run" >&2
  array_id=$(run_sbatch --job-name "bk-shard-$name" \
    --array "$missing${max_running:+%$max_running}" \
    --output "$out/logs/shard-%a.%A.log" --cpus-per-task "$threads" \
    "${sbatch_args[@]}" "$here/shard.sbatch" "${job_args[@]}" "$threads" \
    "${extra[@]}")
  dependency=(--dependency "afterok:$array_id" --kill-on-invalid-dep=yes)
elif [ "$force" = 0 ] && [ -s "$out/report.json" ]; then
  echo "reconstruct_array.sh: $name: all $num_shards shards and" \
       "$out/report.json exist: nothing to do (--force runs the merge)" >&2
  echo "- -"
  exit 0
else
  echo "reconstruct_array.sh: $name: all $num_shards shards exist" >&2
fi
merge_id=$(run_sbatch --job-name "bk-merge-$name" "${dependency[@]}" \
  --output "$out/logs/merge.%j.log" --cpus-per-task "$merge_threads" \
  "${sbatch_args[@]}" "$here/merge.sbatch" "${job_args[@]}" "$merge_threads" \
  "${extra[@]}")
[ "$dry_run" = 1 ] || echo "$array_id $merge_id" >"$out/jobs.txt"
echo "$array_id $merge_id"
