# cyclictest beside a benchmark (sourced, not run): the standard loop-latency instrument measured
# in the same window as our own 1 kHz loops, so a figure reads as "ours vs what this machine gives
# any SCHED_FIFO thread right now". cyclictest's latency and PeriodicLoop's jitter_us are the same
# quantity: wake-up time minus the absolute deadline (clock_nanosleep TIMER_ABSTIME, CLOCK_MONOTONIC).
#   ct_start OUT.json SECONDS [PRIO] [CPU] [DELAY]  starts one cyclictest thread at 1 kHz in the
#                                      background (PRIO 0: SCHED_OTHER; CPU: pinned there), after
#                                      DELAY s: started beside processes that are still starting,
#                                      its first periods see their start-up (exec, DDS discovery),
#                                      which a node's own loop statistics never include
#   ct_wait                            waits for it
#   ct_summary OUT.json SECONDS [LABEL] prints "LABEL p50 p99 max missed of periods" (us) and,
#                                      with CT_JSON=1, the same as a JSON object on one line
# Missed: wake-ups later than one period (1000 us) plus the periods cyclictest skipped after
# an overrun, of SECONDS * 1000 periods.
# Needs cyclictest (Debian rt-tests) and root or an rtprio limit for PRIO > 0.

ct_need() {
  command -v cyclictest >/dev/null && return 0
  if [ "$(id -u)" = 0 ]; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq rt-tests >/dev/null || true
  fi
  command -v cyclictest >/dev/null || { echo "cyclictest not found: apt-get install rt-tests" >&2; return 1; }
}

ct_start() {
  local out=$1 secs=$2 prio=${3:-80} cpu=${4:-} delay=${5:-0}
  local pin=()
  [ -n "$cpu" ] && pin=(-a "$cpu")
  ct_need || return 1
  # -m: lock memory as our nodes do; -h 20000: 20 ms histogram, the host's stalls are 10-50 ms
  # and longer ones count as overflows (kept as > 20 ms in the percentiles).
  (sleep "$delay"; exec cyclictest -m -t1 -p"$prio" -i1000 -D"${secs}" -q -h 20000 "${pin[@]}" --json="$out") >/dev/null 2>&1 &
  CT_PID=$!
}

ct_wait() { [ -n "${CT_PID:-}" ] && wait "$CT_PID" 2>/dev/null; CT_PID=; }

ct_summary() {
  local json=()
  [ "${CT_JSON:-0}" = 1 ] && json=(--json)
  python3 "$(dirname "${BASH_SOURCE[0]}")/cyclictest_summary.py" "$1" "$2" "${3:-cyclictest}" "${json[@]}"
}
