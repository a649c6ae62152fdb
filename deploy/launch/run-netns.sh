#!/usr/bin/env bash
# run-local.sh across two network namespaces: the leader (Fast DDS) and teleop_delay in
# namespace teleop-l, the follower (Cyclone DDS) in teleop-f, joined by a veth pair
# (10.77.0.1 <-> 10.77.0.2). The relay's follower-side participant reaches the follower
# over the veth, as it would over a real network. Needs root (ip netns). Same options and
# output as run-local.sh; the namespaces are removed on exit.
#
#   sudo deploy/launch/run-netns.sh [--scenario FILE] [--profile FILE] [--duration S] [--out DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
# shellcheck source=common.sh
source "$here/common.sh"

scenario="$root/sim/scenarios/spatial_rtsbt.yaml"
profile="$root/deploy/profiles/dissertation.yaml"
duration=""
out="$root/out/netns-$(date -u +%Y%m%d-%H%M%S)"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --scenario) scenario="$2"; shift 2 ;;
    --profile) profile="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "run-netns.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
build="$(teleop_find_build "$root")"
nl=teleop-l nf=teleop-f
if ! ip netns add "$nl" 2>/dev/null; then echo "run-netns.sh: cannot create network namespaces (root needed)" >&2; exit 1; fi
ip netns add "$nf"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  ip netns del "$nl" 2>/dev/null || true
  ip netns del "$nf" 2>/dev/null || true
}
trap cleanup EXIT INT TERM
ip link add veth-tl netns "$nl" type veth peer name veth-tf netns "$nf"
ip -n "$nl" addr add 10.77.0.1/24 dev veth-tl
ip -n "$nf" addr add 10.77.0.2/24 dev veth-tf
for ns in "$nl" "$nf"; do ip -n "$ns" link set lo up multicast on; done
ip -n "$nl" link set veth-tl up multicast on
ip -n "$nf" link set veth-tf up multicast on

mkdir -p "$out"
dur_args=()
[[ -n "$duration" ]] && dur_args=(--duration "$duration")
echo "teleop: netns $nl (leader, delay) <-veth-> $nf (follower); scenario $(basename "$scenario"), profile $(basename "$profile"); output $out"
ip netns exec "$nl" "$build/delay_emulator/teleop_delay" --profile "$profile" --leader-domain 0 --leader-dds fastdds \
  --follower-domain 1 --follower-dds cyclonedds --json "$out/delay.json" -q >"$out/delay.log" 2>&1 &
delay_pid=$!; pids+=("$delay_pid")
ip netns exec "$nf" "$build/follower/teleop_follower" --config "$scenario" --dds cyclonedds --domain 1 \
  --log "$out/follower" "${dur_args[@]}" >"$out/follower.log" 2>&1 &
follower_pid=$!; pids+=("$follower_pid")
ip netns exec "$nl" "$build/leader/teleop_leader" --config "$scenario" --dds fastdds --domain 0 \
  --log "$out/leader" --no-plots "${dur_args[@]}" >"$out/leader.log" 2>&1 &
leader_pid=$!; pids+=("$leader_pid")
rc_l=0; rc_f=0
wait "$leader_pid" || rc_l=$?
wait "$follower_pid" || rc_f=$?
kill -TERM "$delay_pid" 2>/dev/null || true
wait "$delay_pid" || true
echo "leader exit $rc_l, follower exit $rc_f"
teleop_print_table "$out"
exit "$rc_f"
