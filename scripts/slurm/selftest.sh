#!/usr/bin/env bash
# Runs scripts/slurm/ for real on a single-node Slurm cluster started on this
# machine, and checks that the sharded result is byte-identical to the
# one-process run:
#   1. installs Debian's slurm-wlm and munge if missing (apt-get);
#   2. starts munged with a generated key, slurmctld and slurmd (CPUs=2,
#      one partition, no accounting) with a generated slurm.conf, all in a
#      temp folder, on free local ports, in the foreground of background
#      jobs (no systemd needed);
#   3. renders a synthetic sequence, submits its sharded reconstruction with
#      submit_manifest.sh and, alongside, runs the one-process
#      `bundlekit reconstruct`; compares trajectory.txt and mesh.ply;
#   4. a second submission while the first is queued is refused (exit 2);
#   5. deletes one shard and the result, resubmits (reconstruct_array.sh):
#      only that shard runs again, the others are reused, and the result is
#      the same bytes;
#   6. stops the daemons and removes the temp folder (on any exit).
# usage: selftest.sh [BUNDLEKIT]   (or env BUNDLEKIT; default build/bundlekit)
#   BUNDLE_SLURM_FRAMES    frames of the synthetic sequence (default 40)
#   BUNDLE_SLURM_SHARDS    shards (default 3)
#   BUNDLE_SLURM_TIMEOUT   seconds to wait for each submission (default 300)
#   BUNDLE_SLURM_KEEP=1    keep the temp folder (logs, outputs)
# Exit status: 0 passed, or skipped with a "SKIP:" line saying why (not root,
# no slurm/munge and apt-get cannot install them); 1 failed (the logs are
# printed); 2 bad usage.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
bundlekit=${1:-${BUNDLEKIT:-$repo/build/bundlekit}}
frames=${BUNDLE_SLURM_FRAMES:-40}
num_shards=${BUNDLE_SLURM_SHARDS:-3}
timeout=${BUNDLE_SLURM_TIMEOUT:-300}
start_time=$SECONDS

say() { echo "slurm selftest: $*"; }
skip() { echo "SKIP: slurm selftest: $*"; exit 0; }
who="slurm selftest"
# shellcheck source=local_cluster.sh
source "$here/local_cluster.sh"

if [ ! -x "$bundlekit" ]; then
  echo "slurm selftest: no bundlekit binary at $bundlekit (build it, or pass its path)" >&2
  exit 2
fi
bundlekit=$(realpath "$bundlekit")
start_local_cluster

"$bundlekit" synth --out "$tmp/seq" --frames "$frames" --no-mesh --quiet ||
  fail "bundlekit synth failed"

# Submits the sequence through submit_manifest.sh (a one-line manifest:
# $1 = manifest) or reconstruct_array.sh ($1 = array); sets array_id, merge_id.
submit() {
  local ids
  if [ "$1" = manifest ]; then
    printf '# selftest\nseq out\n' >"$tmp/manifest.txt"
    ids=$("$here/submit_manifest.sh" --bundlekit "$bundlekit" \
            --shards "$num_shards" --threads 1 --merge-threads 2 \
            "$tmp/manifest.txt" | cut -f3-) ||
      fail "submit_manifest.sh failed"
  else
    ids=$("$here/reconstruct_array.sh" --bundlekit "$bundlekit" \
            --shards "$num_shards" --threads 1 "$tmp/seq" "$tmp/out") ||
      fail "reconstruct_array.sh failed"
  fi
  read -r array_id merge_id <<<"$ids"
  [ "$array_id" = - ] || submitted+=("$array_id")
  submitted+=("$merge_id")
}

same_result() {
  local f
  for f in trajectory.txt mesh.ply; do
    cmp "$tmp/one/$f" "$tmp/out/$f" ||
      fail "$1: $f of the sharded run differs from the one-process run"
  done
}

t0=$SECONDS
submit manifest
say "submitted $num_shards shards of $frames frames: array $array_id, merge $merge_id"
# The same submission again while the first is queued: refused, exit 2.
set +e
twice=$("$here/reconstruct_array.sh" --bundlekit "$bundlekit" --shards \
          "$num_shards" --threads 1 "$tmp/seq" "$tmp/out" 2>&1)
status=$?
set -e
[ "$status" = 2 ] && [[ $twice == *"still in the queue"* ]] ||
  fail "a second submission while the first is queued gave exit $status: $twice"
say "a second submission while the first is queued is refused"
# The reference, while the cluster works on the shards.
"$bundlekit" reconstruct "$tmp/seq" --out "$tmp/one" --threads 1 --quiet ||
  fail "the one-process bundlekit reconstruct failed"
wait_jobs "$array_id" "$merge_id"
same_result "first submission"
say "sharded run = one-process run, byte for byte ($((SECONDS - t0)) s)"

# A lost shard: only it runs again; the others are reused.
lost=$(sed -n 2p "$tmp/out/plan.txt")
rm -rf "$tmp/out/shards/${lost/:/_}" "$tmp/out"/{trajectory.txt,mesh.ply,report.json}
t0=$SECONDS
submit array
[ "$array_id" != - ] || fail "resubmission ran no shard"
tasks=$(scontrol -o show job "$array_id" | grep -c 'JobId=')
[ "$tasks" = 1 ] || fail "resubmission ran $tasks shards, not the 1 lost"
wait_jobs "$array_id" "$merge_id"
same_result "resubmission of shard $lost"
say "resubmitted shard $lost alone, the others reused, same bytes ($((SECONDS - t0)) s)"
say "PASS in $((SECONDS - start_time)) s"
