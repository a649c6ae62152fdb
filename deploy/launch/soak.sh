#!/usr/bin/env bash
# The soak (issue 17, item 2): the main job's three processes (run-local.sh's layout: follower on
# Cyclone DDS domain 41, teleop_delay, leader on Fast DDS domain 40, SCHED_FIFO when allowed) for N
# minutes on a link with jitter, 5 % loss and a delay step every 60 s (generated profile, every
# delay below its Tbar). Every --sample-s (10 s) it samples each process's RSS, open fds, threads
# and its SCHED_FIFO thread's run-queue wait per slice from /proc; at the end it reads the
# follower's log.csv (sync error per 10 s of session time) and both summaries (loop jitter),
# writes OUT/soak.json, OUT/soak.dat and OUT/soak.png (gnuplot), and fails (exit 1) on RSS slope
# above --rss-slope KiB/min after the warm-up, a changing fd or thread count, or a sync error
# whose rms / p99 in the last window is more than 10 % off the first.
#
#   deploy/launch/soak.sh [--minutes N=30] [--out DIR] [--scenario FILE] [--sample-s S=10]
#                         [--rss-slope KIB_PER_MIN=1] [--warmup-s S=60 (N <= 5: 30)]
# No recording (teleop_record would write ~20 MB a minute). Exit: 0 pass, 1 growth or drift or a
# process failed, 2 usage.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
# shellcheck source=common.sh
source "$here/common.sh"

minutes=30
out="$root/out/soak-$(date -u +%Y%m%d-%H%M%S)"
scenario="$root/sim/scenarios/spatial_rtsbt.yaml"
sample_s=10
rss_slope=1
warmup=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --minutes) minutes="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --sample-s) sample_s="$2"; shift 2 ;;
    --rss-slope) rss_slope="$2"; shift 2 ;;
    --warmup-s) warmup="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "soak.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[[ -n "$warmup" ]] || { if awk -v m="$minutes" 'BEGIN{exit !(m <= 5)}'; then warmup=30; else warmup=60; fi; }
command -v python3 >/dev/null || { echo "soak.sh: python3 is needed" >&2; exit 2; }

bt="${TELEOP_BUILD_DIR:-$root/build}"
need=()
[[ -x "$bt/leader/teleop_leader" ]] || need+=(teleop_leader)
[[ -x "$bt/follower/teleop_follower" ]] || need+=(teleop_follower)
[[ -x "$bt/delay_emulator/teleop_delay" ]] || need+=(teleop_delay_app)
if [[ ${#need[@]} -gt 0 ]]; then
  [[ -f "$bt/CMakeCache.txt" ]] || cmake -S "$root" -B "$bt" -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build "$bt" --target "${need[@]}" -j2
fi
build="$(teleop_find_build "$root")"
mkdir -p "$out/bin"
# A private copy: a relink of the build tree during a 30 min run must not change what runs.
cp "$build/leader/teleop_leader" "$build/follower/teleop_follower" "$build/delay_emulator/teleop_delay" "$out/bin/"
bin="$out/bin"
py="$here/fault_campaign/soak.py"
python3 "$py" profile --base "$root/deploy/profiles/dissertation.yaml" --out "$out"
duration=$((minutes * 60))
period=$(python3 "$py" scenario --base "$scenario" --seconds "$duration" --out "$out/scenario.yaml")
scenario_name="$(basename "$scenario")"
scenario="$out/scenario.yaml"
node_rt=() relay_rt=()
rtprio="$(ulimit -r 2>/dev/null || echo 0)"
if [[ $EUID -eq 0 || "$rtprio" == unlimited || "${rtprio:-0}" -ge 85 ]]; then node_rt=(--fifo 80) relay_rt=(--fifo 85); fi

pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done; }
trap cleanup EXIT
trap 'exit 130' INT TERM

# Domains 40/41: away from run-local.sh (0/1) and the tests, so a soak does not meet them.
echo "soak: ${minutes} min of $scenario_name (operator schedule repeated every $period s) through the soak profile (jitter, 5 % loss, delay steps); output $out"
"$bin/teleop_delay" --profile "$out/soak.yaml" --leader-domain 40 --leader-dds fastdds --follower-domain 41 \
  --follower-dds cyclonedds --json "$out/delay.json" -q "${relay_rt[@]}" >"$out/delay.log" 2>&1 &
relay_pid=$!; pids+=("$relay_pid")
"$bin/teleop_follower" --config "$scenario" --dds cyclonedds --domain 41 --log "$out/follower" --duration "$duration" \
  --no-plots "${node_rt[@]}" >"$out/follower.log" 2>&1 &
follower_pid=$!; pids+=("$follower_pid")
"$bin/teleop_leader" --config "$scenario" --dds fastdds --domain 40 --log "$out/leader" --duration "$duration" \
  --no-plots "${node_rt[@]}" >"$out/leader.log" 2>&1 &
leader_pid=$!; pids+=("$leader_pid")

: >"$out/samples.jsonl"
t0=$(date +%s.%N)
next=0
while kill -0 "$leader_pid" 2>/dev/null || kill -0 "$follower_pid" 2>/dev/null; do
  now=$(date +%s.%N)
  el=$(awk -v a="$now" -v b="$t0" 'BEGIN{printf "%.1f", a-b}')
  if awk -v e="$el" -v n="$next" 'BEGIN{exit !(e >= n)}'; then
    python3 "$py" sample --t "$el" --pid leader="$leader_pid" follower="$follower_pid" relay="$relay_pid" >>"$out/samples.jsonl"
    next=$((next + sample_s))
    [[ $((next % 300)) -eq 0 ]] && echo "soak: $(awk -v e="$el" 'BEGIN{printf "%.0f", e/60}') of ${minutes} min"
  fi
  sleep 0.5
done
rc_l=0; rc_f=0
wait "$leader_pid" || rc_l=$?
wait "$follower_pid" || rc_f=$?
kill -TERM "$relay_pid" 2>/dev/null || true
rc_r=0; wait "$relay_pid" || rc_r=$?
pids=()
printf 'leader %s\nfollower %s\nrelay %s\n' "$rc_l" "$rc_f" "$rc_r" >"$out/rc.txt"

rc=0
python3 "$py" judge --out "$out" --rss-slope-kib-min "$rss_slope" --warmup-s "$warmup" --period-s "$period" || rc=$?
if command -v gnuplot >/dev/null; then
  gnuplot <<EOF || echo "soak: gnuplot failed" >&2
set terminal pngcairo size 1200,1000 noenhanced
set output "$out/soak.png"
set multiplot layout 4,1 title "soak: $minutes min, $scenario_name (schedule every $period s), jitter + 5 % loss + delay steps"
set key outside right
set grid
set xlabel "time [s]"
set ylabel "RSS [MiB]"
plot "$out/soak.dat" u 1:(\$2/1024) w lp t "leader", "" u 1:(\$5/1024) w lp t "follower", "" u 1:(\$8/1024) w lp t "relay"
set ylabel "open fds / threads"
plot "$out/soak.dat" u 1:3 w lp t "leader fds", "" u 1:6 w lp t "follower fds", "" u 1:9 w lp t "relay fds", \
     "" u 1:4 w l dt 2 t "leader threads", "" u 1:7 w l dt 2 t "follower threads", "" u 1:10 w l dt 2 t "relay threads"
set ylabel "FIFO wait/slice [us]"
plot "$out/soak.dat" u 1:11 w lp t "leader loop", "" u 1:12 w lp t "follower loop", "" u 1:13 w lp t "relay"
set xlabel "session time [s]"
set ylabel "sync error [m]"
plot "$out/sync.dat" u 1:2 w lp t "rms per 10 s", "" u 1:3 w l t "p99 per 10 s"
unset multiplot
EOF
fi
echo "soak: $out/soak.json, $out/soak.png"
exit "$rc"
