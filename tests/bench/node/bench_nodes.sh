#!/usr/bin/env bash
# Node benchmarks (figures for docs/nodes.md), all in one run so they see the same machine:
#  1. loop period jitter p99 and missed deadlines at 1 kHz, leader + follower, without and
#     with a busy loop on the other core (nodes pinned to CPU 0, load on CPU 1);
#  2. latency the nodes add above raw DDS: node one-way delay p50 (direct, no relay) minus half
#     the teleop_ping --raw round trip p50, same vendor pairing (leader Fast DDS -> follower Cyclone);
#  3. emulator accuracy: delivered minus configured delay (relay's own release lateness, and
#     the follower's measured one-way delay minus T_r) with the dissertation profile.
#  4. cyclictest (tests/bench/runtime/cyclictest.sh) in the same windows as 1., at the nodes'
#     priority and on their CPU: the machine's own figure beside the loops'.
# Prints a table and one JSON line.
# Usage: tests/bench/node/bench_nodes.sh [--build DIR] [--seconds S] [--fifo P] [--spin-us N]
#   --spin-us N: nodes and relay wake N us early and spin onto each deadline/release
set -euo pipefail
BUILD_DIR=${BUILD_DIR:-build}
SECONDS_RUN=15
FIFO=0
SPIN=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD_DIR=$2; shift 2 ;;
    --seconds) SECONDS_RUN=$2; shift 2 ;;
    --fifo) FIFO=$2; shift 2 ;;
    --spin-us) SPIN=$2; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_nodes: unknown argument $1" >&2; exit 2 ;;
  esac
done
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
L="$BUILD_DIR/leader/teleop_leader"; F="$BUILD_DIR/follower/teleop_follower"
D="$BUILD_DIR/delay_emulator/teleop_delay"; P="$BUILD_DIR/tools/teleop_ping/teleop_ping"
for x in "$L" "$F" "$D" "$P"; do [ -x "$x" ] || { echo "bench_nodes: $x not built" >&2; exit 2; }; done
SC="$ROOT/sim/scenarios/spatial_rtsbt.yaml"
source "$ROOT/tests/bench/runtime/cyclictest.sh"
ct_need || exit 2
OUT=$(mktemp -d /tmp/bench_nodes.XXXXXX)
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT
rt=()
[ "$FIFO" -gt 0 ] && rt=(--fifo "$FIFO" --mlock)
rt+=(--spin-us "$SPIN")
relay_rt=(--spin-us "$SPIN")
# The relay above the loops (as the launcher): its releases are the emulated link's timing.
[ "$FIFO" -gt 0 ] && relay_rt+=(--fifo $((FIFO + ${RELAY_ABOVE:-5})))

# pair NAME DOMAIN [node options...]: leader + follower directly on one domain. No operator
# schedule: with a direct link (no 0.3/0.4 s delay) the forced phases of spatial_rtsbt are not
# what is measured here (and the follower was seen to diverge there, see docs/nodes.md).
pair() {
  local name=$1 dom=$2; shift 2
  set -- --set 'operator.schedule=[]' "$@"
  "$F" --config "$SC" --dds cyclonedds --domain "$dom" --duration "$SECONDS_RUN" --log "$OUT/$name/f" --no-plots -q "${rt[@]}" "$@" &
  local fp=$!
  "$L" --config "$SC" --dds fastdds --domain "$dom" --duration "$SECONDS_RUN" --log "$OUT/$name/l" --no-plots -q "${rt[@]}" "$@"
  wait "$fp"
}
j() { jq -r "$1" "$2"; }

echo "bench_nodes: ${SECONDS_RUN} s sessions, spatial_rtsbt, load average $(cut -d' ' -f1-3 /proc/loadavg)" >&2
ct_start "$OUT/ct_idle.json" $((SECONDS_RUN - 3)) "$FIFO" "" 2
pair idle 211
ct_wait
raw=$("$P" pong --dds cyclonedds --raw --domain 212 --duration 600 >/dev/null 2>&1 & echo $!)
PIDS+=("$raw")
raw_json=$("$P" ping --dds fastdds --raw --domain 212 --rate 1000 --samples 5000 --json)
kill "$raw" 2>/dev/null || true
taskset -c 1 sh -c 'while :; do :; done' &
busy=$!; PIDS+=("$busy")
ct_start "$OUT/ct_load.json" $((SECONDS_RUN - 3)) "$FIFO" 0 2
pair load 213 --cpu 0
ct_wait
kill "$busy" 2>/dev/null || true
"$D" --profile "$ROOT/deploy/profiles/dissertation.yaml" --leader-domain 214 --follower-domain 215 --json "$OUT/delay.json" -q "${relay_rt[@]}" >/dev/null &
dp=$!; PIDS+=("$dp")
"$F" --config "$SC" --dds cyclonedds --domain 215 --duration "$SECONDS_RUN" --log "$OUT/emu/f" --no-plots -q "${rt[@]}" &
fp=$!
"$L" --config "$SC" --dds fastdds --domain 214 --duration "$SECONDS_RUN" --log "$OUT/emu/l" --no-plots -q "${rt[@]}"
wait "$fp"; kill -TERM "$dp"; wait "$dp" || true

raw_p50=$(sed -E 's/.*"p50":([-0-9.e+]+).*/\1/' <<<"$raw_json")
node_p50_us=$(jq '.node.one_way_delay_s.p50*1e6' "$OUT/idle/f/summary.json")
added=$(awk -v n="$node_p50_us" -v r="$raw_p50" 'BEGIN{printf "%.1f", n - r/2}')
# The sender's share: nominal tick time -> its write call (wake-up lateness + control step).
pub_p50_us=$(jq '.node.publish_lateness_s.p50*1e6' "$OUT/idle/l/summary.json")
transport_added=$(awk -v n="$node_p50_us" -v p="$pub_p50_us" -v r="$raw_p50" 'BEGIN{printf "%.1f", n - p - r/2}')
printf "\n%-44s %12s %12s\n" "" "no load" "other core busy"
for side in l f; do
  nm=$([ $side = l ] && echo leader || echo follower)
  printf "%-44s %12s %12s\n" "$nm loop jitter p99 [us]" "$(j .node.loop.jitter_us.p99 $OUT/idle/$side/summary.json)" "$(j .node.loop.jitter_us.p99 $OUT/load/$side/summary.json)"
  printf "%-44s %12s %12s\n" "$nm missed deadlines [%]" "$(j '.node.loop.missed_fraction*100000|round/1000' $OUT/idle/$side/summary.json)" "$(j '.node.loop.missed_fraction*100000|round/1000' $OUT/load/$side/summary.json)"
done
ct_i=$(CT_JSON=1 ct_summary "$OUT/ct_idle.json" $((SECONDS_RUN - 3)) idle)
ct_l=$(CT_JSON=1 ct_summary "$OUT/ct_load.json" $((SECONDS_RUN - 3)) load)
printf "%-44s %12s %12s\n" "cyclictest p99 [us] (same window)" "$(jq .p99_us <<<"$ct_i")" "$(jq .p99_us <<<"$ct_l")"
printf "%-44s %12s %12s\n" "cyclictest missed [%]" "$(jq '.missed/.periods*100000|round/1000' <<<"$ct_i")" "$(jq '.missed/.periods*100000|round/1000' <<<"$ct_l")"
printf "%-44s %12s\n" "raw DDS round trip p50 [us] (teleop_ping --raw)" "$raw_p50"
printf "%-44s %12s\n" "node one-way p50 leader->follower [us]" "$node_p50_us"
printf "%-44s %12s\n" "added by the nodes at p50 [us]" "$added"
printf "%-44s %12s\n" "  of which leader tick -> write p50 [us]" "$pub_p50_us"
printf "%-44s %12s\n" "  write -> follower listener above raw [us]" "$transport_added"
emu_late=$(jq '[.channels[] | select(.channel|startswith("state")) | .release_lateness_us.p99] | max' "$OUT/delay.json")
emu_node=$(jq '(.node.one_way_delay_s.p99 - 0.3)*1e6' "$OUT/emu/f/summary.json")
printf "%-44s %12s\n" "emulator release lateness p99 [us]" "$emu_late"
printf "%-44s %12s\n" "follower one-way p99 minus T_r [us]" "$emu_node"
jq -cn --argjson idle_l "$(jq .node.loop "$OUT/idle/l/summary.json")" --argjson idle_f "$(jq .node.loop "$OUT/idle/f/summary.json")" \
  --argjson load_l "$(jq .node.loop "$OUT/load/l/summary.json")" --argjson load_f "$(jq .node.loop "$OUT/load/f/summary.json")" \
  --argjson raw "$raw_json" --argjson node_p50 "$node_p50_us" --argjson added "$added" \
  --argjson pub "$pub_p50_us" --argjson tr_added "$transport_added" --argjson spin "$SPIN" \
  --argjson emu_late "$emu_late" --argjson emu_node "$emu_node" --arg load "$(cut -d' ' -f1-3 /proc/loadavg)" --argjson ct_idle "$ct_i" --argjson ct_load "$ct_l" \
  '{bench:"nodes", loadavg:$load, loop:{idle:{leader:$idle_l, follower:$idle_f}, busy_other_core:{leader:$load_l, follower:$load_f}},
    cyclictest:{idle:$ct_idle, busy_other_core:$ct_load},
    spin_us:$spin, raw_ping:$raw, node_one_way_p50_us:$node_p50, node_added_p50_us:$added,
    leader_tick_to_write_p50_us:$pub, write_to_listener_added_p50_us:$tr_added,
    emulator:{release_lateness_p99_us:$emu_late, follower_one_way_p99_minus_Tr_us:$emu_node}}'
rm -rf "$OUT"
