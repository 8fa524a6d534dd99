#!/usr/bin/env bash
# Submits the sharded reconstruction of every sequence of a manifest to
# Slurm, each as its own job array + dependent merge job
# (scripts/slurm/reconstruct_array.sh).
# usage: submit_manifest.sh [OPTIONS] MANIFEST [-- ARGS...]
#   MANIFEST   one sequence a line: SEQUENCE OUT [CONFIG], separated by
#              blanks (so no blanks inside a path); relative paths are
#              relative to the manifest's folder; '#' starts a comment;
#              blank lines are skipped
#   --config FILE   config of the lines that name none
#   OPTIONS, ARGS   those of reconstruct_array.sh (--shards, --threads,
#                   --merge-threads, --bundlekit, --sbatch, --max-running,
#                   --force, --dry-run)
# Every line is checked before anything is submitted: a line with too few or
# too many fields, a missing sequence or config, or an output folder of two
# lines is an error naming MANIFEST:LINE, and nothing is submitted.
# stdout: one line per sequence "MANIFEST:LINE OUT ARRAY_JOB_ID MERGE_JOB_ID"
# (tab-separated; "-" for a job not needed). Resubmitting the manifest after
# a failure runs only what is missing. Exit status: 0 all submitted, 1 some
# submission failed (the others went on), 2 bad usage or manifest.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

usage() {
  awk '/^# usage:/ { on = 1 } on && !/^#/ { exit } on { sub(/^# ?/, ""); print }' \
    "${BASH_SOURCE[0]}" >&2
  exit "${1:-2}"
}
die() { echo "submit_manifest.sh: $*" >&2; exit 2; }

options=()
default_config=
manifest=
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --config) default_config=${2:?--config needs a file}; shift 2 ;;
    --config=*) default_config=${1#*=}; shift ;;
    # Options of reconstruct_array.sh with a value.
    --bundlekit|--shards|--chunks-per-shard|--threads|--merge-threads|--max-running|--sbatch)
      [ $# -ge 2 ] || die "$1 needs a value"
      options+=("$1" "$2"); shift 2 ;;
    -h|--help) usage 0 ;;
    --) shift; extra=("$@"); break ;;
    --force|--dry-run|--bundlekit=*|--shards=*|--chunks-per-shard=*|--threads=*|--merge-threads=*|--max-running=*|--sbatch=*)
      options+=("$1"); shift ;;
    -*) die "unknown option $1 (--help lists them)" ;;
    *) [ -z "$manifest" ] || usage; manifest=$1; shift ;;
  esac
done
[ -n "$manifest" ] || usage
[ -f "$manifest" ] || die "no manifest $manifest"
if [ -n "$default_config" ]; then
  [ -f "$default_config" ] || die "--config $default_config: no such file"
  default_config=$(realpath "$default_config")
fi
base=$(cd "$(dirname "$manifest")" && pwd)
resolve() { case $1 in /*) echo "$1" ;; *) echo "$base/$1" ;; esac; }

# Check every line first: a bad line 100 must not leave 99 submitted.
where=() sequences=() outs=() configs=()
declare -A out_line=()
errors=0
number=0
while IFS= read -r line || [ -n "$line" ]; do
  number=$((number + 1))
  line=${line%%#*}
  read -r -a fields <<<"$line" || true
  [ ${#fields[@]} -gt 0 ] || continue
  here_line="$manifest:$number"
  if [ ${#fields[@]} -gt 3 ] || [ ${#fields[@]} -lt 2 ]; then
    echo "$here_line: ${#fields[@]} fields; expected SEQUENCE OUT [CONFIG]" >&2
    errors=$((errors + 1))
    continue
  fi
  sequence=$(resolve "${fields[0]}")
  out=$(realpath -m "$(resolve "${fields[1]}")")
  config=$default_config
  [ ${#fields[@]} -lt 3 ] || config=$(resolve "${fields[2]}")
  if [ ! -e "$sequence" ]; then
    echo "$here_line: no sequence ${fields[0]} ($sequence)" >&2
    errors=$((errors + 1))
  fi
  if [ -n "$config" ] && [ ! -f "$config" ]; then
    echo "$here_line: no config file ${fields[2]} ($config)" >&2
    errors=$((errors + 1))
  fi
  if [ -n "${out_line[$out]:-}" ]; then
    echo "$here_line: output folder ${fields[1]} is also that of line ${out_line[$out]}" >&2
    errors=$((errors + 1))
  fi
  out_line[$out]=$number
  where+=("$here_line") sequences+=("$sequence") outs+=("$out") configs+=("$config")
done <"$manifest"
[ "$errors" = 0 ] || die "$manifest: $errors error(s), nothing submitted"
[ ${#sequences[@]} -gt 0 ] || die "$manifest: no sequence"

failed=0
for i in "${!sequences[@]}"; do
  config_option=()
  [ -z "${configs[$i]}" ] || config_option=(--config "${configs[$i]}")
  if ids=$("$here/reconstruct_array.sh" "${options[@]}" "${config_option[@]}" \
             "${sequences[$i]}" "${outs[$i]}" -- "${extra[@]}"); then
    read -r array_id merge_id <<<"$ids"
    printf '%s\t%s\t%s\t%s\n' "${where[$i]}" "${outs[$i]}" "$array_id" "$merge_id"
  else
    echo "submit_manifest.sh: ${where[$i]}: ${sequences[$i]} was not submitted" >&2
    failed=$((failed + 1))
  fi
done
if [ "$failed" != 0 ]; then
  echo "submit_manifest.sh: $failed of ${#sequences[@]} sequences not submitted" >&2
  exit 1
fi
