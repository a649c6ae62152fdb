#!/usr/bin/env bash
# Leader loop jitter with and without a device thread (docs/input.md, "Measured"): pairs of
# 20 s sessions, --input scenario vs --input spacemouse with teleop_spacenavd_emulator sending
# a motion event every 1 ms (the device thread wakes at 1 kHz beside the loop); leader and
# follower on one Cyclone DDS domain (94), --fifo 80 (run as root or with an rtprio limit).
# Prints the leader's own loop statistics (summary.json node.loop) and, measured in the same
# 20 s, cyclictest's (one SCHED_FIFO 80 thread at 1 kHz: what this machine gives any loop right
# now; tests/bench/runtime/cyclictest.sh). A benchmark: figures only.
#   bash tests/bench/input/bench_input_jitter.sh [BUILD_DIR] [PAIRS]
set -u
cd "$(dirname "${BASH_SOURCE[0]}")/../../.."
B="${1:-build}"
pairs="${2:-2}"
S=sim/scenarios/spatial_rtsbt.yaml
source tests/bench/runtime/cyclictest.sh
ct_need || exit 2
out="${TMPDIR:-/tmp}/teleop_input_bench"; rm -rf $out; mkdir -p $out
cat > $out/script.spnav <<'X'
0.0 press 0
0.0 motion 200 -150 100 0 0 0
X
for pair in $(seq 1 "$pairs"); do
  for mode in scenario spacemouse; do
    d=$out/$mode-$pair; mkdir -p $d
    extra=()
    if [[ $mode == spacemouse ]]; then
      $B/input/teleop_spacenavd_emulator --socket $d/spnav.sock --script $out/script.spnav --repeat-ms 1 > $d/emu.log 2>&1 &
      E=$!
      extra=(--input spacemouse --input-device $d/spnav.sock --set operator.input.workspace_half_m=5 --set operator.input.scale=0.02)
    fi
    ct_start $d/cyclictest.json 17 80 "" 2
    $B/follower/teleop_follower --config $S --dds cyclonedds --domain 94 --duration 20 --log $d/f --no-plots -q --fifo 80 > $d/f.log 2>&1 &
    F=$!
    sleep 0.3
    $B/leader/teleop_leader --config $S --dds cyclonedds --domain 94 --duration 20 --log $d/l --no-plots -q --fifo 80 "${extra[@]}" > $d/l.log 2>&1
    wait $F
    [[ $mode == spacemouse ]] && { kill $E; wait $E; }
    ct_wait
    python3 - "$d" "$mode" <<'P'
import json,sys
j=json.load(open(sys.argv[1]+'/l/summary.json'))
lp=j['node']['loop']; i=j.get('input',{})
print(f"leader --input {sys.argv[2]:<10}", 'p50',lp['jitter_us']['p50'],'p99',lp['jitter_us']['p99'],'max',round(lp['jitter_us']['max']),'missed',lp['missed_deadlines'],'of',lp['ticks'],'samples',i.get('samples'))
P
    ct_summary $d/cyclictest.json 17 "  cyclictest (2 s .. 19 s)"
  done
done
