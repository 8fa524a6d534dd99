# Sourced by scripts/test.sh and scripts/sanitizers.sh: times named stages.
#   stage NAME CMD...   runs CMD, records NAME, its wall time and the CPU time
#                       (user+sys of every process it waited for), returns
#                       CMD's exit status.
#   stage_report        prints the table of the stages so far.
# BUNDLE_STAGE_LOG (a file) collects the stages of nested scripts, so the
# outermost script's report lists them all.
if [ -z "${BUNDLE_STAGE_LOG:-}" ]; then
  BUNDLE_STAGE_LOG=$(mktemp)
  export BUNDLE_STAGE_LOG
  _stage_log_owner=1
fi

# Sets _stage_cpu_now to the children's user+sys CPU seconds of this shell so
# far (bash's `times`; it must run in this shell, not in a $(...) subshell).
_stage_cpu() {
  local f
  f=$(mktemp)
  times >"$f"
  _stage_cpu_now=$(tail -n 1 "$f" | awk '{ s = 0; for (i = 1; i <= 2; i++) {
    split($i, a, "m"); sub("s", "", a[2]); s += a[1] * 60 + a[2] }
    printf "%.1f", s }')
  rm -f "$f"
}

stage() {
  local name=$1 status=0 start cpu0
  shift
  start=$(date +%s.%N)
  _stage_cpu
  cpu0=$_stage_cpu_now
  "$@" || status=$?
  _stage_cpu
  awk -v n="$name" -v w0="$start" -v w1="$(date +%s.%N)" -v c0="$cpu0" \
      -v c1="$_stage_cpu_now" -v s="$status" \
      'BEGIN { printf "%s\t%.0f\t%.0f\t%s\n", n, w1 - w0, c1 - c0, s }' \
      >>"$BUNDLE_STAGE_LOG"
  return "$status"
}

stage_report() {
  [ -s "$BUNDLE_STAGE_LOG" ] || return 0
  echo "stage times (wall and CPU user+sys, seconds):"
  awk -F'\t' '{ printf "  %-38s %6d s wall %7d s CPU%s\n", $1, $2, $3,
                ($4 == 0 ? "" : "  FAILED (exit " $4 ")"); w += $2; c += $3 }
              END { printf "  %-38s %6d s wall %7d s CPU\n", "total", w, c }' \
      "$BUNDLE_STAGE_LOG"
  if [ -n "${_stage_log_owner:-}" ]; then rm -f "$BUNDLE_STAGE_LOG"; fi
}
