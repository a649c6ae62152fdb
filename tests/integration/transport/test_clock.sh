#!/usr/bin/env bash
# teleop_clock over real DDS between processes: a server whose clock is off by a known amount
# (--offset-ms) is found within the probe's stated uncertainty, same-vendor and cross-vendor,
# for a positive and a negative offset; a probe without a server ends with exit 4.
# Also through teleop_delay with the dissertation profile (its `clock` class is an ideal link):
# the probe on the leader's domain finds the server on the follower's domain.
# Usage: test_clock.sh TELEOP_CLOCK [TELEOP_DELAY PROFILE]
set -u
CLK=$1
RELAY=${2:-}
PROFILE=${3:-}
fail=0
domain=$(( 150 + RANDOM % 60 ))
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT

check() {  # server_dds probe_dds offset_ms
  local sdds=$1 pdds=$2 off=$3 out
  "$CLK" serve --dds "$sdds" --domain "$domain" --offset-ms "$off" --duration 30 >/dev/null 2>&1 &
  local spid=$!; pids+=($spid)
  out=$("$CLK" probe --dds "$pdds" --domain "$domain" --count 40 --rate 40 --json 2>&1 | tail -n 1)
  kill "$spid" 2>/dev/null; wait "$spid" 2>/dev/null
  if echo "$out" | jq -e --argjson off "$off" \
      '(.offset_s != null) and (((.offset_s + $off / 1000) | fabs) <= .uncertainty_s + 1e-6) and (.uncertainty_s < 0.01)' \
      >/dev/null 2>&1; then
    echo "PASS: server $sdds (clock +$off ms), probe $pdds: $out"
  else
    echo "FAIL: server $sdds (clock +$off ms), probe $pdds: $out"; fail=1
  fi
  domain=$((domain + 1))
}
check cyclonedds cyclonedds 250
check cyclonedds fastdds -1234.5
check fastdds cyclonedds 42
if [ -n "$RELAY" ]; then
  ld=$domain fd=$((domain + 1)); domain=$((domain + 2))
  "$RELAY" --profile "$PROFILE" --leader-domain "$ld" --leader-dds fastdds --follower-domain "$fd" \
    --follower-dds cyclonedds -q >/dev/null 2>&1 &
  pids+=($!)
  "$CLK" serve --dds cyclonedds --domain "$fd" --offset-ms 300 --duration 40 >/dev/null 2>&1 &
  pids+=($!)
  out=$("$CLK" probe --dds fastdds --domain "$ld" --count 40 --rate 40 --json 2>&1 | tail -n 1)
  if echo "$out" | jq -e '(.offset_s != null) and (((.offset_s + 0.3) | fabs) <= .uncertainty_s + 1e-6) and (.uncertainty_s < 0.01)' \
      >/dev/null 2>&1; then
    echo "PASS: through teleop_delay (fastdds domain $ld -> cyclonedds domain $fd, clock +300 ms): $out"
  else
    echo "FAIL: through teleop_delay: $out"; fail=1
  fi
fi
"$CLK" probe --dds cyclonedds --domain "$domain" --count 4 --match-timeout 2 >/dev/null 2>&1
rc=$?
if [ "$rc" -eq 4 ]; then echo "PASS: no server -> exit 4"; else echo "FAIL: no server -> exit $rc (expected 4)"; fail=1; fi
exit $fail
