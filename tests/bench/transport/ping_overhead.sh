#!/usr/bin/env bash
# Transport overhead benchmark: teleop_ping through the project's transport vs --raw (vendor
# API directly), for fastdds->fastdds, cyclonedds->cyclonedds, fastdds->cyclonedds and
# cyclonedds->fastdds, in the same run. Default: one ping process alternates transport and raw
# sample by sample (ping --interleave, pong --both), so both modes see the same machine state;
# --separate runs them as separate processes, alternating which goes first. Medians over repeats.
# Ping and pong run under SCHED_FIFO (chrt -f 20, inherited by the DDS threads) when allowed,
# so a busy host's other work does not drown the difference; --no-fifo turns that off.
# Prints a table and one JSON line with the p50 ratios (target <= 1.15).
# Usage: tests/bench/transport/ping_overhead.sh [--build DIR] [--samples N] [--rate HZ]
#                      [--repeats R] [--reliable] [--separate] [--no-fifo] [--domain D]
set -euo pipefail

BUILD_DIR=${BUILD_DIR:-build}
SAMPLES=5000
RATE=1000
REPEATS=2
RELIABLE=""
DOMAIN=200
METHOD=interleave
FIFO=auto
TARGET=1.15
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD_DIR=$2; shift 2 ;;
    --samples) SAMPLES=$2; shift 2 ;;
    --rate) RATE=$2; shift 2 ;;
    --repeats) REPEATS=$2; shift 2 ;;
    --reliable) RELIABLE="--reliable"; shift ;;
    --separate) METHOD=separate; shift ;;
    --no-fifo) FIFO=off; shift ;;
    --domain) DOMAIN=$2; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "ping_overhead: unknown argument $1" >&2; exit 2 ;;
  esac
done
PING="$BUILD_DIR/tools/teleop_ping/teleop_ping"
[ -x "$PING" ] || { echo "ping_overhead: $PING not built (cmake --build $BUILD_DIR --target teleop_ping)" >&2; exit 2; }

RT=()
if [ "$FIFO" = auto ] && command -v chrt >/dev/null && chrt -f 20 true 2>/dev/null; then
  RT=(chrt -f 20)
fi
PONG_PID=""
cleanup() { if [ -n "$PONG_PID" ]; then kill "$PONG_PID" 2>/dev/null || true; wait "$PONG_PID" 2>/dev/null || true; fi; }
trap cleanup EXIT

field() { sed -E "s/.*\"$1\":([-0-9.e+]+).*/\1/" <<<"$2"; }

# run_one PING_DDS PONG_DDS MODE -> prints teleop_ping's JSON line
run_one() {
  local a=$1 b=$2 mode=$3 raw=""
  [ "$mode" = raw ] && raw="--raw"
  "${RT[@]}" "$PING" pong --dds "$b" $raw $RELIABLE --domain "$DOMAIN" --duration 600 2>/dev/null &
  PONG_PID=$!
  local out
  out=$("${RT[@]}" "$PING" ping --dds "$a" $raw $RELIABLE --domain "$DOMAIN" --rate "$RATE" --samples "$SAMPLES" --json)
  kill "$PONG_PID" 2>/dev/null || true
  wait "$PONG_PID" 2>/dev/null || true
  PONG_PID=""
  echo "$out"
}

# run_interleaved PING_DDS PONG_DDS -> prints two JSON lines (transport, raw) from one ping
run_interleaved() {
  "${RT[@]}" "$PING" pong --dds "$2" --both $RELIABLE --domain "$DOMAIN" --duration 600 2>/dev/null &
  PONG_PID=$!
  local out
  out=$("${RT[@]}" "$PING" ping --dds "$1" --interleave $RELIABLE --domain "$DOMAIN" --rate "$RATE" --samples "$SAMPLES" --json)
  kill "$PONG_PID" 2>/dev/null || true
  wait "$PONG_PID" 2>/dev/null || true
  PONG_PID=""
  echo "$out"
}

record() {  # record PING_DDS PONG_DDS MODE JSON_LINE
  local key="$1>$2>$3"
  P50[$key]="${P50[$key]:-} $(field p50 "$4")"
  P99[$key]="${P99[$key]:-} $(field p99 "$4")"
  MAXV[$key]="${MAXV[$key]:-} $(field max "$4")"
  LOST[$key]=$(( ${LOST[$key]:-0} + $(field lost "$4") ))
}

median() { sort -g | awk '{v[NR]=$1} END {if (NR%2) print v[(NR+1)/2]; else print (v[NR/2]+v[NR/2+1])/2}'; }

PAIRS=("fastdds fastdds" "cyclonedds cyclonedds" "fastdds cyclonedds" "cyclonedds fastdds")
declare -A P50 P99 MAXV LOST R50 R99
SCHED=$([ ${#RT[@]} -gt 0 ] && echo SCHED_FIFO || echo SCHED_OTHER)
printf "teleop_ping overhead: %s samples at %s Hz per mode, %s, %s repeat(s), method %s, %s\n" \
  "$SAMPLES" "$RATE" "$([ -n "$RELIABLE" ] && echo reliable || echo 'best effort')" "$REPEATS" "$METHOD" "$SCHED"
for pair in "${PAIRS[@]}"; do
  set -- $pair
  for r in $(seq 1 "$REPEATS"); do
    if [ "$METHOD" = interleave ]; then
      lines=$(run_interleaved "$1" "$2")
      t_line=$(grep '"mode":"transport"' <<<"$lines")
      r_line=$(grep '"mode":"raw"' <<<"$lines")
    else
      # Alternate which mode goes first, so neither gains from going first or second.
      if [ $((r % 2)) -eq 1 ]; then
        r_line=$(run_one "$1" "$2" raw); t_line=$(run_one "$1" "$2" transport)
      else
        t_line=$(run_one "$1" "$2" transport); r_line=$(run_one "$1" "$2" raw)
      fi
    fi
    record "$1" "$2" transport "$t_line"
    record "$1" "$2" raw "$r_line"
    # The ratio within one repeat (same machine state), medians taken over the repeats.
    R50["$1>$2"]="${R50["$1>$2"]:-} $(awk -v t="$(field p50 "$t_line")" -v r="$(field p50 "$r_line")" 'BEGIN {printf "%.4f", t / r}')"
    R99["$1>$2"]="${R99["$1>$2"]:-} $(awk -v t="$(field p99 "$t_line")" -v r="$(field p99 "$r_line")" 'BEGIN {printf "%.4f", t / r}')"
  done
done

printf "\n%-24s %-10s %10s %10s %10s %8s\n" "ping -> pong" "mode" "p50 us" "p99 us" "max us" "lost"
json_pairs=""
all_ok=true
for pair in "${PAIRS[@]}"; do
  set -- $pair
  for mode in raw transport; do
    key="$1>$2>$mode"
    p50=$(tr ' ' '\n' <<<"${P50[$key]}" | grep . | median)
    p99=$(tr ' ' '\n' <<<"${P99[$key]}" | grep . | median)
    mx=$(tr ' ' '\n' <<<"${MAXV[$key]}" | grep . | median)
    printf "%-24s %-10s %10.1f %10.1f %10.1f %8s\n" "$1 -> $2" "$mode" "$p50" "$p99" "$mx" "${LOST[$key]}"
    eval "m_${mode}_p50=$p50; m_${mode}_p99=$p99"
  done
  ratio50=$(tr ' ' '\n' <<<"${R50["$1>$2"]}" | grep . | median | awk '{printf "%.3f", $1}')
  ratio99=$(tr ' ' '\n' <<<"${R99["$1>$2"]}" | grep . | median | awk '{printf "%.3f", $1}')
  ratios50=$(tr ' ' '\n' <<<"${R50["$1>$2"]}" | grep . | awk '{printf "%s%.3f", (NR > 1 ? "," : ""), $1}')
  ok=$(awk -v x="$ratio50" -v t="$TARGET" 'BEGIN {print (x <= t) ? "true" : "false"}')
  [ "$ok" = true ] || all_ok=false
  printf "%-24s %-10s %10s %10s   (median of per-repeat ratios [%s]; target p50 <= %s: %s)\n" "" "ratio" "$ratio50" "$ratio99" "$ratios50" "$TARGET" "$ok"
  json_pairs+="${json_pairs:+,}{\"ping_dds\":\"$1\",\"pong_dds\":\"$2\",\"raw_p50_us\":$m_raw_p50,\"transport_p50_us\":$m_transport_p50,\"ratio_p50\":$ratio50,\"ratios_p50\":[$ratios50],\"raw_p99_us\":$m_raw_p99,\"transport_p99_us\":$m_transport_p99,\"ratio_p99\":$ratio99}"
done
LOAD=$(cut -d' ' -f1 /proc/loadavg)
echo "load average (1 min) at the end: $LOAD on $(nproc) CPUs"
echo "{\"bench\":\"transport_ping_overhead\",\"load_avg_1m\":$LOAD,\"method\":\"$METHOD\",\"sched\":\"$SCHED\",\"samples\":$SAMPLES,\"rate_hz\":$RATE,\"repeats\":$REPEATS,\"reliable\":$([ -n "$RELIABLE" ] && echo true || echo false),\"target_ratio_p50\":$TARGET,\"all_within_target\":$all_ok,\"pairs\":[$json_pairs]}"
