# Sourced, not run: a single-node Slurm cluster on this machine, for
# scripts/slurm/selftest.sh and scripts/bench_slurm.sh. The caller defines
# say (progress) and skip (a "SKIP:" line, exit 0), sets `who` (the prefix of
# its messages) and `timeout` (the seconds wait_jobs waits), and calls
# start_local_cluster, which
#   - skips unless root; installs Debian's slurm-wlm and munge if missing;
#   - makes the temp folder $tmp (kept on exit with BUNDLE_SLURM_KEEP=1);
#   - starts munged with a generated key, slurmctld and slurmd (CPUs=2, one
#     partition, no accounting) with a generated slurm.conf ($SLURM_CONF),
#     on free local ports, in the foreground of background jobs (no
#     systemd), and stops them on any exit, cancelling the jobs whose ids
#     the caller added to `submitted`.
# Also defined: fail (prints the job logs under $tmp/*/logs and the daemon
# logs, exit 1), wait_for, wait_jobs.
daemons=()   # pids of the daemons start_local_cluster started
submitted=() # job ids, cancelled on exit
tmp=

tools=(munged munge unmunge slurmctld slurmd sbatch squeue sinfo scontrol scancel)
have_tools() {
  local t
  for t in "${tools[@]}"; do command -v "$t" >/dev/null || return 1; done
}

install_slurm() {
  local apt_log
  [ "$(id -u)" = 0 ] ||
    skip "needs root to install slurm-wlm/munge and to run slurmd (uid $(id -u))"
  have_tools && return 0
  command -v apt-get >/dev/null ||
    skip "slurm-wlm/munge are not installed and there is no apt-get"
  say "installing slurm-wlm and munge (apt-get)"
  apt_log=$(mktemp)
  apt_install() {
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
      --no-install-recommends slurm-wlm munge >>"$apt_log" 2>&1
  }
  if ! apt_install && ! { apt-get update -q >>"$apt_log" 2>&1 && apt_install; }; then
    tail -n 5 "$apt_log"
    rm -f "$apt_log"
    skip "apt-get could not install slurm-wlm and munge (above)"
  fi
  rm -f "$apt_log"
  have_tools || skip "slurm-wlm and munge installed, but no ${tools[*]} on PATH"
}

cleanup() {
  local status=$? pid alive deadline
  trap - EXIT INT TERM
  if [ ${#submitted[@]} -gt 0 ]; then
    scancel "${submitted[@]}" 2>/dev/null || true
  fi
  for pid in "${daemons[@]}"; do kill "$pid" 2>/dev/null || true; done
  # They save their state and exit within a second or so; 5 s at most.
  deadline=$((SECONDS + 5))
  while [ "$SECONDS" -lt "$deadline" ]; do
    alive=0
    for pid in "${daemons[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ "$alive" = 1 ] || break
    sleep 0.1
  done
  for pid in "${daemons[@]}"; do kill -9 "$pid" 2>/dev/null || true; done
  if [ "${BUNDLE_SLURM_KEEP:-0}" = 1 ]; then
    say "kept $tmp"
  else
    rm -rf "$tmp"
  fi
  exit "$status"
}

fail() {
  local f
  echo "FAIL: $who: $*" >&2
  for f in "$tmp"/*/logs/*; do
    [ -f "$f" ] || continue
    echo "----- $f" >&2
    tail -n 30 "$f" >&2
  done
  for f in munged slurmctld slurmd; do
    # A daemon that died before it opened its log said why on stderr (.out).
    if [ -s "$tmp/log/$f.log" ]; then f=$f.log; else f=$f.out; fi
    [ -s "$tmp/log/$f" ] || continue
    echo "----- $tmp/log/$f (last 15 lines)" >&2
    tail -n 15 "$tmp/log/$f" >&2
  done
  exit 1
}

# Waits up to $1 seconds for the command $2... to succeed.
wait_for() {
  local seconds=$1 t0=$SECONDS
  shift
  until "$@" >/dev/null 2>&1; do
    [ $((SECONDS - t0)) -lt "$seconds" ] || return 1
    sleep 0.5
  done
}

# A free TCP port on the loopback, other than $1 (if given).
free_port() {
  local port
  while :; do
    port=$((20000 + RANDOM % 20000))
    [ "$port" != "${1:-}" ] || continue
    (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null || { echo "$port"; return; }
  done
}

start_local_cluster() {
  install_slurm
  tmp=$(mktemp -d /tmp/bundlekit-slurm.XXXXXX)
  trap cleanup EXIT
  trap 'exit 130' INT
  trap 'exit 143' TERM
  mkdir -p "$tmp"/{munge,state,spool,log,run}
  chmod 0755 "$tmp" "$tmp/munge"  # munged: its socket must be reachable

  # munge: its own key and socket, so that a system munged (if any) is untouched.
  dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
  chmod 0400 "$tmp/munge/munge.key"
  socket=$tmp/munge/munge.socket
  munged --foreground --force --key-file="$tmp/munge/munge.key" \
    --socket="$socket" --pid-file="$tmp/run/munged.pid" \
    --seed-file="$tmp/munge/munged.seed" --log-file="$tmp/log/munged.log" \
    >>"$tmp/log/munged.log" 2>&1 &
  daemons+=($!)
  munge_works() { munge -S "$socket" -n | unmunge -S "$socket"; }
  wait_for 30 munge_works || fail "munged did not start"

  ctld_port=$(free_port)
  slurmd_port=$(free_port "$ctld_port")
  export SLURM_CONF=$tmp/slurm.conf
  cat >"$SLURM_CONF" <<EOF
ClusterName=bundlekit-selftest
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=selftest Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  slurmctld -D -i -f "$SLURM_CONF" >>"$tmp/log/slurmctld.out" 2>&1 &
  daemons+=($!)
  slurmd -D -f "$SLURM_CONF" -N localhost >>"$tmp/log/slurmd.out" 2>&1 &
  daemons+=($!)
  node_idle() { [ "$(sinfo -h -n localhost -o %T)" = idle ]; }
  wait_for 60 node_idle ||
    fail "the node did not come up idle: $(sinfo -h -o '%T %E' 2>&1)"
  say "cluster up: slurmctld :$ctld_port, slurmd :$slurmd_port, $(sinfo -h -o '%P %D node(s) %c CPUs %T')"
}

# Waits for the jobs $@ to leave the queue and checks that all completed.
wait_jobs() {
  local t0=$SECONDS states
  while [ -n "$(squeue -h -j "$(IFS=,; echo "$*")" -o %i 2>/dev/null)" ]; do
    [ $((SECONDS - t0)) -lt "$timeout" ] ||
      fail "jobs $* still queued after $timeout s: $(squeue -h -o '%i %T %R')"
    sleep 1
  done
  # One line per job or array task: "ID STATE EXIT".
  states=$(for job in "$@"; do scontrol -o show job "$job"; done |
    awk '{ delete v; for (i = 1; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
           id = v["JobId"]
           if (v["ArrayTaskId"] != "") id = v["ArrayJobId"] "_" v["ArrayTaskId"]
           print id, v["JobState"], "exit=" v["ExitCode"] }')
  if echo "$states" | grep -qv ' COMPLETED '; then
    fail "jobs did not all complete: $(echo "$states" | paste -sd';' | sed 's/;/; /g')"
  fi
}