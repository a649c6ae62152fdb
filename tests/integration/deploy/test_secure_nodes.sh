#!/usr/bin/env bash
# The nodes themselves under DDS Security (not just teleop_ping): a secured Fast DDS leader and
# a secured Cyclone DDS follower (material from deploy/security/make-security.sh, profiles via
# the vendors' environment variables, no node option) run a short session and exchange states;
# an unsecured follower gets no session with the secured leader (exit 4: no peer).
# The Fast DDS side initiates the PKI-DH handshake (the only direction that works across
# vendors, docs/deploy.md): the leader starts first.
# Usage: test_secure_nodes.sh LEADER FOLLOWER MAKE_SECURITY_SH SCENARIO
set -u
LEADER=$1 FOLLOWER=$2 MAKE=$3 SCENARIO=$4
work=$(mktemp -d /tmp/teleop-secnodes.XXXXXX)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
fail=0
domain=$(( 100 + RANDOM % 100 ))
bash "$MAKE" "$work/sec" leader follower >/dev/null 2>&1 || { echo "FAIL: make-security.sh"; exit 1; }
# A direct pair (no relay): the measured delays are far below the scenario's bounds.
common=(--config "$SCENARIO" --domain "$domain" --duration 4 --no-plots)

FASTRTPS_DEFAULT_PROFILES_FILE="$work/sec/leader/fastdds.xml" \
  "$LEADER" "${common[@]}" --dds fastdds --peer-timeout 25 --log "$work/leader" >"$work/leader.log" 2>&1 &
lpid=$!; pids+=($lpid)
sleep 1
CYCLONEDDS_URI="file://$work/sec/follower/cyclonedds.xml" \
  "$FOLLOWER" "${common[@]}" --dds cyclonedds --peer-timeout 25 --log "$work/follower" >"$work/follower.log" 2>&1
frc=$?
wait "$lpid"; lrc=$?
acc=$(jq -r '.node.accepted' "$work/follower/summary.json" 2>/dev/null)
lacc=$(jq -r '.node.accepted' "$work/leader/summary.json" 2>/dev/null)
if [ "$frc" -eq 0 ] && [ "$lrc" -eq 0 ] && [ "${acc:-0}" -gt 2000 ] && [ "${lacc:-0}" -gt 2000 ]; then
  echo "PASS: secured fastdds leader <-> secured cyclonedds follower: follower accepted $acc, leader $lacc states"
else
  echo "FAIL: secured pair: leader exit $lrc (accepted $lacc), follower exit $frc (accepted $acc)"
  tail -n 5 "$work/leader.log" "$work/follower.log"; fail=1
fi

# A secured leader and a follower without credentials: no session, the follower gives up.
FASTRTPS_DEFAULT_PROFILES_FILE="$work/sec/leader/fastdds.xml" \
  "$LEADER" "${common[@]}" --dds fastdds --peer-timeout 12 >"$work/leader2.log" 2>&1 &
pids+=($!)
sleep 1
"$FOLLOWER" "${common[@]}" --dds cyclonedds --peer-timeout 8 --log "$work/rogue" >"$work/rogue.log" 2>&1
rrc=$?
if [ "$rrc" -eq 4 ] && [ ! -f "$work/rogue/summary.json" ]; then
  echo "PASS: follower without credentials got no session (exit 4: $(tail -n 1 "$work/rogue.log"))"
else
  echo "FAIL: follower without credentials: exit $rrc (expected 4, no peer)"; tail -n 5 "$work/rogue.log"; fail=1
fi
exit $fail
