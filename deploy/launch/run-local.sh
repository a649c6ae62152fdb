#!/usr/bin/env bash
# The README's main command: follower + delay emulator + leader as three processes on this
# host (leader on Fast DDS in domain 0, follower on Cyclone DDS in domain 1, teleop_delay
# between them with the dissertation's T_r = 0.3 s / T_s = 0.4 s), then a summary table
# and the plots in the output folder.
#
#   deploy/launch/run-local.sh [--scenario FILE] [--profile FILE] [--duration S] [--out DIR]
#                              [--leader-dds V] [--follower-dds V] [--no-rt] [--spin-us N]
#                              [--no-record] [--dashboard PORT]
#                              [--input spacemouse|gamepad [--input-device PATH] | --input browser]
#                              [-- extra node options]
# The session is recorded into OUT/session.mcap (teleop_record on both domains: every sample as
# it crossed the network, docs/record.md); --no-record skips it. --dashboard PORT also serves a
# live view of both domains on http://127.0.0.1:PORT/ (teleop_dashboard, docs/dashboard.md).
# --input: a person moves the leader with a 3-D mouse (spacenavd) or a gamepad (evdev node)
# instead of the scenario's operator schedule; hold the engage button to move (docs/input.md).
# --input browser: drag the leader's target in the live page (needs --dashboard PORT, which is
# then started with --allow-input, on 127.0.0.1 only).
# The three control/relay loops run SCHED_FIFO (priority 80, nodes; 85, relay: its releases are
# the link's timing) when this user may (root, or an rtprio limit >= 85); --no-rt runs them with
# normal scheduling. --spin-us N: the loops wake N us early and spin onto each deadline (an idle
# host then adds ~40 us less latency; a loaded one does worse, docs/nodes.md "Spinning").
# On a terminal it prints a progress line every 2 s (session time, sync error, lambda, modes).
# Exit code: the follower's (0 ok; see docs/nodes.md), or 1 when a process failed to start.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
# shellcheck source=common.sh
source "$here/common.sh"

scenario="$root/sim/scenarios/spatial_rtsbt.yaml"
profile="$root/deploy/profiles/dissertation.yaml"
duration=""
out="$root/out/run-$(date -u +%Y%m%d-%H%M%S)"
leader_dds=fastdds
follower_dds=cyclonedds
extra=()
rt=1
spin=0
record=1
dashboard_port=""
input_kind=""
input_args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --scenario) scenario="$2"; shift 2 ;;
    --profile) profile="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --leader-dds) leader_dds="$2"; shift 2 ;;
    --follower-dds) follower_dds="$2"; shift 2 ;;
    --no-rt) rt=0; shift ;;
    --spin-us) spin="$2"; shift 2 ;;
    --no-record) record=0; shift ;;
    --dashboard) dashboard_port="$2"; shift 2 ;;
    --input) input_args+=(--input "$2"); input_kind="$2"; shift 2 ;;
    --input-device) input_args+=(--input-device "$2"); shift 2 ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "run-local.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
if [[ "$input_kind" == browser && -z "$dashboard_port" ]]; then
  echo "run-local.sh: --input browser needs --dashboard PORT (the page is the input)" >&2; exit 2
fi
build="$(teleop_find_build "$root")"
mkdir -p "$out"
dur_args=()
[[ -n "$duration" ]] && dur_args=(--duration "$duration")
scen_s="${duration:-$(awk '/^duration_s:/{print $2}' "$scenario")}"
echo "teleop: scenario $(basename "$scenario") (${scen_s} s), profile $(basename "$profile"), leader $leader_dds / follower $follower_dds; output $out"

# Without SCHED_FIFO a busy host starves the 1 kHz loops (measured: 100 ms stalls, the follower
# holding 17 times in 14 s under two compiler jobs); with it the same load costs little.
node_rt=() relay_rt=()
if [[ $rt -eq 1 ]]; then
  rtprio="$(ulimit -r 2>/dev/null || echo 0)"
  if [[ $EUID -eq 0 || "$rtprio" == unlimited || "${rtprio:-0}" -ge 85 ]]; then
    node_rt=(--fifo 80) relay_rt=(--fifo 85)
  else
    echo "teleop: normal scheduling (not root and rtprio limit ${rtprio}); README 'Real-time scheduling' says how to allow it"
  fi
fi
node_rt+=(--spin-us "$spin") relay_rt+=(--spin-us "$spin")

pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done; }
trap cleanup INT TERM

# The recorder first, so it sees the handshake; normal scheduling, it is off the loops' path.
if [[ $record -eq 1 && -x "$build/tools/teleop_record/teleop_record" ]]; then
  "$build/tools/teleop_record/teleop_record" --dds "$leader_dds" --domain 0 --dds2 "$follower_dds" --domain2 1 \
    --out "$out/session.mcap" >"$out/record.json" 2>"$out/record.log" &
  record_pid=$!; pids+=("$record_pid")
else
  record_pid=""
fi
# Opt-in live view (web page + Foxglove WebSocket); it only listens, like the recorder, unless
# --input browser makes the page the leader's input.
dashboard_pid=""
if [[ -n "$dashboard_port" ]]; then
  if [[ -x "$build/tools/teleop_dashboard/teleop_dashboard" ]]; then
    dashboard_args=()
    [[ "$input_kind" == browser ]] && dashboard_args+=(--allow-input)
    "$build/tools/teleop_dashboard/teleop_dashboard" --dds "$leader_dds" --domain 0 --dds2 "$follower_dds" --domain2 1 \
      --port "$dashboard_port" "${dashboard_args[@]}" >"$out/dashboard.log" 2>&1 &
    dashboard_pid=$!; pids+=("$dashboard_pid")
    echo "teleop: live view on http://127.0.0.1:$dashboard_port/ (Foxglove: ws://127.0.0.1:$dashboard_port/)"
  else
    echo "teleop: --dashboard: $build/tools/teleop_dashboard/teleop_dashboard is not built" >&2
  fi
fi
"$build/delay_emulator/teleop_delay" --profile "$profile" --leader-domain 0 --leader-dds "$leader_dds" \
  --follower-domain 1 --follower-dds "$follower_dds" --json "$out/delay.json" -q "${relay_rt[@]}" >"$out/delay.log" 2>&1 &
delay_pid=$!; pids+=("$delay_pid")
"$build/follower/teleop_follower" --config "$scenario" --dds "$follower_dds" --domain 1 --log "$out/follower" \
  "${dur_args[@]}" "${node_rt[@]}" "${extra[@]}" >"$out/follower.log" 2>&1 &
follower_pid=$!; pids+=("$follower_pid")
"$build/leader/teleop_leader" --config "$scenario" --dds "$leader_dds" --domain 0 --log "$out/leader" --no-plots \
  "${dur_args[@]}" "${node_rt[@]}" "${input_args[@]}" "${extra[@]}" >"$out/leader.log" 2>&1 &
leader_pid=$!; pids+=("$leader_pid")

# Progress on a terminal only (quiet when piped): the follower's newest log row (flushed once a
# second) gives session time, sync error, lambda and both supervisor modes, every 2 s.
if [[ -t 1 ]]; then
  (
    modes=(sync run degraded hold fault)
    while kill -0 "$leader_pid" 2>/dev/null; do
      sleep 2
      row="$(tail -n 1 "$out/follower/log.csv" 2>/dev/null || true)"
      hdr="$(head -n 1 "$out/follower/log.csv" 2>/dev/null || true)"
      [[ -n "$row" && "$row" != "$hdr" ]] || continue
      awk -F, -v h="$hdr" -v total="$duration" -v m="${modes[*]}" 'BEGIN { n = split(h, c, ","); for (i = 1; i <= n; ++i) k[c[i]] = i; split(m, name, " ") }
        { ml = $k["mode_r"] + 1; mf = $k["mode_s"] + 1
          printf "\rteleop: t %6.1f s%s  sync error %.3f m  lambda %.2f  mode leader %s, follower %s   ",
                 $1, (total != "" ? " of " total : ""), $k["sync_error"], $k["lambda"], name[ml], name[mf] }' <<<"$row"
    done
    printf '\n'
  ) &
  progress_pid=$!
fi

rc_l=0; rc_f=0
wait "$leader_pid" || rc_l=$?
wait "$follower_pid" || rc_f=$?
[[ -n "${progress_pid:-}" ]] && wait "$progress_pid" 2>/dev/null || true
kill -TERM "$delay_pid" 2>/dev/null || true
wait "$delay_pid" || true
if [[ -n "$record_pid" ]]; then
  kill -TERM "$record_pid" 2>/dev/null || true
  wait "$record_pid" || echo "teleop: the recorder failed, see $out/record.log" >&2
fi
if [[ -n "$dashboard_pid" ]]; then
  kill -TERM "$dashboard_pid" 2>/dev/null || true
  wait "$dashboard_pid" || echo "teleop: the dashboard failed, see $out/dashboard.log" >&2
fi
echo "leader exit $rc_l, follower exit $rc_f"
if [[ $rc_f -ne 0 || $rc_l -ne 0 ]]; then
  tail -n 5 "$out/leader.log" "$out/follower.log" >&2
fi
teleop_print_table "$out"
exit "$rc_f"
