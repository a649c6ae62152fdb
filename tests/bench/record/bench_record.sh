#!/usr/bin/env bash
# Recording, replay and live-view benchmark (issue 15's bar; figures for docs/record.md and
# docs/dashboard.md), all in one run so the figures see the same machine:
#  1. recording never disturbs the loops: the main job's three processes (follower on Cyclone DDS,
#     teleop_delay with the dissertation profile, leader on Fast DDS, SCHED_FIFO 80/85 when
#     allowed: run-local.sh's layout) in alternating sessions without and with teleop_record on
#     both domains (without, with, without, with, ...); each node's loop jitter p50/p99/max and
#     missed deadlines from its summary.json, per condition as median [min-max] over its sessions;
#     a figure passes when the median of the 'with' sessions is not above the largest 'without'
#     value (inside the 'without' spread, or below it); cyclictest runs beside the nodes in every
#     session (one thread at the nodes' priority, tests/bench/runtime/cyclictest.sh) and reads as
#     a third row: when it moves with the nodes' figures, the machine moved, not our loops;
#  2. replay timing: the last 'with' session's recording, its follower-domain channels replayed by
#     teleop_replay at 1x onto an idle domain with teleop_record there; per state sample (matched by
#     seq) the replayed one-way delay (log time - stamp) minus the recorded one; bar: p99 < 1 ms;
#  3. dashboard CPU: teleop_dashboard on both domains of a running main job (run-local.sh
#     --dashboard's layout) with a page connected (headless chromium when installed, else a python3
#     client that loads the page's files and reads its WebSocket /live); the process's utime+stime
#     over the session as % of one core, per thread (server = main thread, Cyclone's named threads,
#     Fast DDS's unnamed ones); a second session adds a Foxglove client subscribed to every channel.
# Prints a table and one JSON line; everything stays in --out (sessions, recordings, CSV, logs).
# Not part of ctest. Needs python3 (standard library) and the build (TELEOP_BUILD_DIR, default build/).
#
# Usage: tests/bench/record/bench_record.sh [--seconds S=20] [--pairs N=4] [--out DIR]
#          [--domain-base D=160] [--no-rt] [--no-replay] [--no-dashboard] [--no-foxglove]
#          [--client auto|chromium|ws] [--machine LABEL]
#   domains: loop session k uses D+(2k mod 40) (leader) and the next (follower), the replay D+40,
#   the dashboard sessions D+42..D+45: away from run-local.sh (0/1), the tests (10-99) and the
#   other benches (40/41, 211-215).
# Exit: 0 every bar item that ran passed, 1 one did not (or a session failed), 2 usage / not built.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
seconds=20
pairs=4
out="$root/out/bench-record-$(date -u +%Y%m%d-%H%M%S)"
base=160
rt=1
do_replay=1
do_dash=1
do_fox=1
client=auto
machine=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --pairs) pairs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --domain-base) base="$2"; shift 2 ;;
    --no-rt) rt=0; shift ;;
    --no-replay) do_replay=0; shift ;;
    --no-dashboard) do_dash=0; shift ;;
    --no-foxglove) do_fox=0; shift ;;
    --client) client="$2"; shift 2 ;;
    --machine) machine="$2"; shift 2 ;;
    -h|--help) sed -n '2,28p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_record: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -ge 8 ]] || { echo "bench_record: --seconds must be an integer >= 8" >&2; exit 2; }
[[ "$pairs" =~ ^[0-9]+$ && "$pairs" -ge 2 ]] || { echo "bench_record: --pairs must be an integer >= 2 (a spread needs two)" >&2; exit 2; }
[[ "$client" =~ ^(auto|chromium|ws)$ ]] || { echo "bench_record: --client auto|chromium|ws" >&2; exit 2; }
# Debian's python3 first: a pyenv shim forks a shell per call, slow on a loaded host.
py3="$(command -v /usr/bin/python3 || command -v python3 || true)"
[[ -n "$py3" ]] || { echo "bench_record: python3 is needed" >&2; exit 2; }
py="$here/bench_record.py"

bt="${TELEOP_BUILD_DIR:-$root/build}"
L="$bt/leader/teleop_leader"; F="$bt/follower/teleop_follower"; D="$bt/delay_emulator/teleop_delay"
REC="$bt/tools/teleop_record/teleop_record"; REP="$bt/tools/teleop_replay/teleop_replay"
DASH="$bt/tools/teleop_dashboard/teleop_dashboard"
for x in "$L" "$F" "$D" "$REC"; do [[ -x "$x" ]] || { echo "bench_record: $x not built (TELEOP_BUILD_DIR=$bt)" >&2; exit 2; }; done
dash_skipped=""
[[ $do_replay -eq 1 && ! -x "$REP" ]] && { echo "bench_record: $REP not built: no replay figure" >&2; do_replay=0; }
if [[ $do_dash -eq 1 && ! -x "$DASH" ]]; then dash_skipped="$DASH not built"; do_dash=0; fi
[[ $do_dash -eq 0 && -z "$dash_skipped" ]] && dash_skipped="--no-dashboard"
chromium_bin=""
for c in chromium chromium-browser; do command -v "$c" >/dev/null && { chromium_bin="$(command -v "$c")"; break; }; done
if [[ $do_dash -eq 1 ]]; then
  if [[ "$client" == chromium && -z "$chromium_bin" ]]; then
    dash_skipped="--client chromium, but chromium is not installed (deploy/install-deps.sh does not install it)"; do_dash=0
  elif [[ "$client" == auto ]]; then
    if [[ -n "$chromium_bin" ]]; then client=chromium; else
      client=ws
      echo "bench_record: chromium is not installed (deploy/install-deps.sh does not install it): the page is played by" \
           "a python3 client that loads /, /dashboard.js and /js/chart.min.js once and reads the page's WebSocket /live" >&2
    fi
  fi
fi
if [[ -z "$machine" ]]; then
  machine="$(nproc)-core $(. /etc/os-release && echo "${NAME%% *} ${VERSION_ID:-}")"
  if command -v systemd-detect-virt >/dev/null && systemd-detect-virt -q; then machine+=" VM"; fi
fi
node_rt=() relay_rt=() sched="normal scheduling" ct_prio=0
if [[ $rt -eq 1 ]]; then
  rtprio="$(ulimit -r 2>/dev/null || echo 0)"
  if [[ $EUID -eq 0 || "$rtprio" == unlimited || "${rtprio:-0}" -ge 85 ]]; then
    node_rt=(--fifo 80) relay_rt=(--fifo 85) sched="SCHED_FIFO 80 (nodes) / 85 (relay)" ct_prio=80
  else
    echo "bench_record: normal scheduling (not root and rtprio limit $rtprio)" >&2
  fi
fi
node_rt+=(--spin-us 0) relay_rt+=(--spin-us 0)
source "$root/tests/bench/runtime/cyclictest.sh"
ct_need || exit 2
scenario="$root/sim/scenarios/spatial_rtsbt.yaml"
profile="$root/deploy/profiles/dissertation.yaml"
mkdir -p "$out"
: >"$out/sessions.jsonl"

pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done; }
trap cleanup EXIT
trap 'exit 130' INT TERM
load() { cut -d' ' -f1-3 /proc/loadavg; }
stop() { local p; for p in "$@"; do [[ -n "$p" ]] && kill -TERM "$p" 2>/dev/null || true; done
         for p in "$@"; do [[ -n "$p" ]] && { wait "$p" 2>/dev/null || true; }; done; return 0; }

# session KIND NAME COND PAIR LDOM RECORD CLIENTS: the main job's three processes for $seconds s
# on domains LDOM (leader, Fast DDS) and LDOM+1 (follower, Cyclone DDS), as run-local.sh starts
# them (recorder / dashboard first, then relay, follower, leader; plots off). CLIENTS: "" or
# "page" or "page foxglove" (starts the dashboard; the clients connect 3 s before the nodes
# start). CPU snapshots 3 s after the nodes' start and 2 s before their end.
session() {
  local kind=$1 name=$2 cond=$3 pair=$4 ld=$5 rec=$6 clients=$7 fd=$(($5 + 1))
  local dir="$out/$name" rec_pid="" dash_pid="" port="" cl_pids=() snap=() note=""
  mkdir -p "$dir"
  local la; la="$(load)"
  if [[ $rec -eq 1 ]]; then
    "$REC" --dds fastdds --domain "$ld" --dds2 cyclonedds --domain2 "$fd" --out "$dir/session.mcap" \
      >"$dir/record.json" 2>"$dir/record.log" &
    rec_pid=$!; pids+=("$rec_pid"); snap+=("record=$rec_pid")
  fi
  if [[ -n "$clients" ]]; then
    "$DASH" --dds fastdds --domain "$ld" --dds2 cyclonedds --domain2 "$fd" --port 0 >"$dir/dashboard.log" 2>&1 &
    dash_pid=$!; pids+=("$dash_pid"); snap+=("dashboard=$dash_pid")
    local k
    for k in $(seq 50); do
      port="$(sed -nE 's|.*serving on http://127\.0\.0\.1:([0-9]+)/.*|\1|p' "$dir/dashboard.log" | head -n1)"
      [[ -n "$port" ]] && break; sleep 0.2
    done
    [[ -n "$port" ]] || { echo "bench_record: $name: the dashboard did not report its port (see $dir/dashboard.log)" >&2; }
  fi
  if [[ -n "$port" ]]; then
    local c
    for c in $clients; do
      if [[ "$c" == page && "$client" == chromium ]]; then
        # As tests/integration/dashboard/test_dashboard_browser.cpp starts it; a headless window counts
        # as a background one, so its throttling is off (a person's tab is in front).
        "$chromium_bin" --headless=new --no-sandbox --disable-gpu --hide-scrollbars --window-size=1400,1700 \
          --disable-background-timer-throttling --disable-renderer-backgrounding --disable-backgrounding-occluded-windows \
          --user-data-dir="$dir/chromium-profile" "http://127.0.0.1:$port/" >"$dir/chromium.log" 2>&1 &
        cl_pids+=($!); pids+=($!); snap+=("chromium=$!")
        note="page: headless $chromium_bin"
      else
        "$py3" "$py" ws --port "$port" --mode "$c" --seconds $((seconds + 30)) --out "$dir/client_$c.json" &
        cl_pids+=($!); pids+=($!)
        [[ "$c" == page ]] && note="page: python3 client (/, /dashboard.js, /js/chart.min.js once, then WebSocket /live)"
        [[ "$c" == foxglove ]] && note+="; Foxglove client subscribed to every channel"
      fi
    done
    sleep 3  # the page loaded and connected (and the browser past its start-up) before the session starts
  fi
  "$D" --profile "$profile" --leader-domain "$ld" --leader-dds fastdds --follower-domain "$fd" --follower-dds cyclonedds \
    --json "$dir/delay.json" -q "${relay_rt[@]}" >"$dir/delay.log" 2>&1 &
  local dp=$!; pids+=("$dp"); snap+=("relay=$dp")
  # cyclictest inside the nodes' loop window (they start about 1.5 s after launch): from 2 s to 1 s before the end
  [[ $kind == loops ]] && ct_start "$dir/cyclictest.json" $((seconds - 3)) "$ct_prio" "" 2
  "$F" --config "$scenario" --dds cyclonedds --domain "$fd" --log "$dir/follower" --duration "$seconds" --no-plots \
    "${node_rt[@]}" >"$dir/follower.log" 2>&1 &
  local fp=$!; pids+=("$fp"); snap+=("follower=$fp")
  "$L" --config "$scenario" --dds fastdds --domain "$ld" --log "$dir/leader" --duration "$seconds" --no-plots \
    "${node_rt[@]}" >"$dir/leader.log" 2>&1 &
  local lp=$!; pids+=("$lp"); snap+=("leader=$lp")
  # The CPU window: 3 s after the start to 2 s before the nodes' end, sampled on its own clock by
  # one process started now, so a slow shell on a loaded host does not move the window.
  "$py3" "$py" snap --at 3 --at $((seconds - 2)) "${snap[@]}" >"$dir/cpu.jsonl" &
  local sp=$!; pids+=("$sp")
  local rc_l=0 rc_f=0
  wait "$lp" || rc_l=$?
  wait "$fp" || rc_f=$?
  wait "$sp" || true
  ct_wait
  stop "$dp"
  stop "$rec_pid"
  stop "${cl_pids[@]}" "$dash_pid"
  [[ $rc_l -ne 0 || $rc_f -ne 0 ]] && echo "bench_record: $name: leader exit $rc_l, follower exit $rc_f (see $dir/*.log)" >&2
  "$py3" - "$kind" "$name" "$cond" "$pair" "$ld" "$la" "$rc_l" "$rc_f" "$client" "$note" >>"$out/sessions.jsonl" <<'EOF'
import json, sys
k, n, c, p, d, la, rl, rf, cl, note = sys.argv[1:]
print(json.dumps({"kind": k, "name": n, "dir": n, "cond": c, "pair": int(p), "leader_domain": int(d),
                  "loadavg": la.split(), "rc": {"leader": int(rl), "follower": int(rf)}, "client": cl, "note": note}))
EOF
  echo "bench_record: $name done (load $la; leader $rc_l, follower $rc_f)" >&2
}

load_start="$(load)"
echo "bench_record: $(date -u +%F), $machine, $sched, load average $load_start; $pairs pairs of ${seconds} s sessions; output $out" >&2
k=0
last_with=""
for p in $(seq "$pairs"); do
  for cond in without with; do
    dom=$((base + (2 * k) % 40))
    session loops "loops-$p-$cond" "$cond" "$p" "$dom" "$([[ $cond == with ]] && echo 1 || echo 0)" ""
    [[ $cond == with ]] && last_with="loops-$p-$cond:$((dom + 1))"
    k=$((k + 1))
  done
done

if [[ $do_replay -eq 1 && -n "$last_with" ]]; then
  src="${last_with%%:*}" from="${last_with##*:}" to=$((base + 40))
  rd="$out/replay"; mkdir -p "$rd"
  la="$(load)"
  "$py3" -c 'import json,sys; print(json.dumps({"source": sys.argv[1], "from_domain": int(sys.argv[2]), "to_domain": int(sys.argv[3]), "loadavg": sys.argv[4].split()}))' \
    "$src/session.mcap" "$from" "$to" "$la" >"$rd/replay_meta.json"
  "$REC" --dds cyclonedds --domain "$to" --out "$rd/replay.mcap" >"$rd/record.json" 2>"$rd/record.log" &
  rp=$!; pids+=("$rp")
  sleep 1
  "$REP" "$out/$src/session.mcap" --from-domain "$from" --dds cyclonedds --domain "$to" -q >"$rd/replay.json" 2>"$rd/replay.log" \
    || echo "bench_record: teleop_replay failed (see $rd/replay.log)" >&2
  sleep 1
  stop "$rp"
  "$REC" --export csv "$out/$src/session.mcap" --out "$rd/orig_csv" >"$rd/export_orig.log" 2>&1 || echo "bench_record: export of the original failed" >&2
  "$REC" --export csv "$rd/replay.mcap" --out "$rd/rep_csv" >"$rd/export_rep.log" 2>&1 || echo "bench_record: export of the replay failed" >&2
  echo "bench_record: replay done (load $la)" >&2
fi

if [[ $do_dash -eq 1 ]]; then
  dom=$((base + 42))
  session dashboard "dashboard-page" - 0 "$dom" 0 "page"
  if [[ $do_fox -eq 1 ]]; then session dashboard "dashboard-page-foxglove" - 0 "$((dom + 2))" 0 "page foxglove"; fi
fi
load_end="$(load)"
trap - EXIT
"$py3" "$py" report --out "$out" --date "$(date -u +%F)" --machine "$machine" --load-start "$load_start" --load-end "$load_end" \
  --sched "$sched" --build "$bt" --seconds "$seconds" --pairs "$pairs" --dash-skipped="$dash_skipped"
