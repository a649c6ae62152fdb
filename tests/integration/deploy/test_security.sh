#!/usr/bin/env bash
# DDS Security end to end: material from deploy/security/make-security.sh; a secured
# Fast DDS "leader" and a secured Cyclone DDS "follower" exchange samples; a participant
# without credentials, and one with a certificate from a foreign CA, get nothing through.
# Usage: test_security.sh TELEOP_PING MAKE_SECURITY_SH
set -u
PING=$1
MAKE=$2
work=$(mktemp -d /tmp/teleop-sec.XXXXXX)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
fail=0
domain=$(( 100 + RANDOM % 100 ))

bash "$MAKE" "$work/good" leader follower >/dev/null 2>&1 || { echo "FAIL: make-security.sh"; exit 1; }
bash "$MAKE" "$work/rogue" leader >/dev/null 2>&1 || { echo "FAIL: make-security.sh (rogue CA)"; exit 1; }

# The secured follower side: a Cyclone DDS pong that echoes whatever it accepts.
CYCLONEDDS_URI="file://$work/good/follower/cyclonedds.xml" \
  "$PING" pong --dds cyclonedds --domain "$domain" > "$work/pong.log" 2>&1 &
pids+=($!)
sleep 1

run_ping() {  # name expect(ok|none) env...
  local name=$1 expect=$2; shift 2
  local out
  out=$(env "$@" timeout 30 "$PING" ping --dds fastdds --domain "$domain" --rate 100 --samples 50 \
        --json --match-timeout "${MATCH_TIMEOUT:-12}" 2>&1 | tail -n 1)
  if [ "$expect" = ok ]; then
    if echo "$out" | grep -q '"samples":50' && echo "$out" | grep -q '"lost":0'; then
      echo "PASS: $name: $out"
    else
      echo "FAIL: $name: expected replies, got: $out"; fail=1
    fi
  else
    if echo "$out" | grep -q '"rtt_us"'; then
      echo "FAIL: $name: samples got through: $out"; fail=1
    else
      echo "PASS: $name: refused ($out)"
    fi
  fi
}

run_ping "secured fastdds leader <-> secured cyclonedds follower" ok \
  FASTRTPS_DEFAULT_PROFILES_FILE="$work/good/leader/fastdds.xml"
MATCH_TIMEOUT=8 run_ping "no credentials" none X=1
MATCH_TIMEOUT=8 run_ping "certificate from a foreign CA" none \
  FASTRTPS_DEFAULT_PROFILES_FILE="$work/rogue/leader/fastdds.xml"
exit $fail
