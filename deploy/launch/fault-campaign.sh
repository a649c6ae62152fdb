#!/usr/bin/env bash
# The fault campaign (issue 17, item 1): one short session per fault, leader (Fast DDS, domain 0)
# and teleop_delay in namespace tfc-l, follower (Cyclone DDS, domain 1) in tfc-f, joined by a veth
# pair, as run-netns.sh; teleop_record on both domains beside the relay. Each fault is injected at
# a chosen session time; the judge (fault_campaign/judge.py) reads the nodes' summary.json,
# log.csv and stderr, the relay's JSON and the recording, and prints expected vs observed per
# fault; the table is also written as OUT/campaign.json and campaign.md. Not part of ctest: ~8 min.
#
#   sudo deploy/launch/fault-campaign.sh [--out DIR] [--only NAME[,NAME...]] [--at S=7] [--list]
#
# Faults (names for --only, --list): baseline, kill_{follower,leader,relay} (SIGKILL, restart 2 s
# later), cut_{0.1,1,10} (ip link set down on the follower's veth, then up), cut_asym_1 (l->f
# only, in the relay), stop_follower_{0.05,0.2,1} and stop_leader_0.2 (SIGSTOP/SIGCONT),
# delay_step (T_r 20 -> 80 ms), loss_50, ge_bursts, dup_reorder and bandwidth_cap (whole
# session), disk_full (the output folder is a 64 MiB tmpfs, filled at the fault instant),
# clock_step_+0.5 / clock_step_-0.5 (the system clock, CLOCK_REALTIME, stepped at the fault as an
# NTP step or date -s would, with clock_settime; both namespaces share one kernel, so it steps the
# clock of "both machines" at once; stepped back when the session ends) and
# clock_slew_leader_500ppm (the leader's clock runs 500 ppm fast from its start, --clock-drift-ppm:
# one kernel clock cannot run at two rates).
# Scenario: sim/scenarios/planar_rtsbt_exp.yaml (Tbar 0.04 / 0.04 s; the spatial follower's
# chatter would hide a jump), link 20 / 30 ms (deploy/profiles/short.yaml). The relay cannot
# change its profile while running, so the timed link faults are per-sample delay traces
# (generated into OUT/profiles) that switch at the fault's sample. Exit code: 0 every row as
# expected, 1 a finding, 2 usage/set-up.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
# shellcheck source=common.sh
source "$here/common.sh"

all_faults=(baseline kill_follower kill_leader kill_relay cut_0.1 cut_1 cut_10 cut_asym_1 stop_follower_0.05
            stop_follower_0.2 stop_follower_1 stop_leader_0.2 delay_step loss_50 ge_bursts dup_reorder
            bandwidth_cap disk_full clock_step_+0.5 clock_step_-0.5 clock_slew_leader_500ppm)
out="$root/out/faults-$(date -u +%Y%m%d-%H%M%S)"
only=""
at_s=7
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    --at) at_s="$2"; shift 2 ;;
    --list) printf '%s\n' "${all_faults[@]}"; exit 0 ;;
    -h|--help) sed -n '2,26p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fault-campaign.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
faults=("${all_faults[@]}")
if [[ -n "$only" ]]; then IFS=, read -r -a faults <<<"$only"; fi
for f in "${faults[@]}"; do
  [[ " ${all_faults[*]} " == *" $f "* ]] || { echo "fault-campaign.sh: unknown fault $f (--list)" >&2; exit 2; }
done
[[ $EUID -eq 0 ]] || { echo "fault-campaign.sh: needs root (network namespaces, tmpfs)" >&2; exit 2; }
command -v python3 >/dev/null || { echo "fault-campaign.sh: python3 is needed" >&2; exit 2; }
# Build what is missing (the four binaries only), then copy them: other work may relink the build
# tree during the campaign, and a binary replaced between two sessions would mix versions.
bt="${TELEOP_BUILD_DIR:-$root/build}"
need=()
[[ -x "$bt/leader/teleop_leader" ]] || need+=(teleop_leader)
[[ -x "$bt/follower/teleop_follower" ]] || need+=(teleop_follower)
[[ -x "$bt/delay_emulator/teleop_delay" ]] || need+=(teleop_delay_app)
[[ -x "$bt/tools/teleop_record/teleop_record" ]] || need+=(teleop_record_app)
if [[ ${#need[@]} -gt 0 ]]; then
  [[ -f "$bt/CMakeCache.txt" ]] || cmake -S "$root" -B "$bt" -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build "$bt" --target "${need[@]}" -j2
fi
build="$(teleop_find_build "$root")"
mkdir -p "$out/bin" "$out/profiles"
cp "$build/leader/teleop_leader" "$build/follower/teleop_follower" "$build/delay_emulator/teleop_delay" \
   "$build/tools/teleop_record/teleop_record" "$out/bin/"
bin="$out/bin"
judge="$here/fault_campaign/judge.py"
python3 "$judge" profiles --base "$root/deploy/profiles/short.yaml" --out "$out/profiles" --at "$at_s"

scenario="$root/sim/scenarios/planar_rtsbt_exp.yaml"
profile="$root/deploy/profiles/short.yaml"
session_default_s=20         # each node's --duration (cut_10: 30 s); the fault falls at session time $at_s
restart_after_s=2            # a killed process is started again this long after the kill
nl=tfc-l nf=tfc-f vl=tfc-vl vf=tfc-vf
pids=()
mnt=""
cleanup() {
  unstep_clock || true
  for p in "${pids[@]}"; do kill -CONT "$p" 2>/dev/null || true; kill -KILL "$p" 2>/dev/null || true; done
  if [[ -n "$mnt" ]]; then umount "$mnt" 2>/dev/null || umount -l "$mnt" 2>/dev/null || true; fi
  ip netns del "$nl" 2>/dev/null || true
  ip netns del "$nf" 2>/dev/null || true
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ip netns del "$nl" 2>/dev/null || true
ip netns del "$nf" 2>/dev/null || true
ip netns add "$nl"
ip netns add "$nf"
ip link add "$vl" netns "$nl" type veth peer name "$vf" netns "$nf"
ip -n "$nl" addr add 10.78.0.1/24 dev "$vl"
ip -n "$nf" addr add 10.78.0.2/24 dev "$vf"
for ns in "$nl" "$nf"; do ip -n "$ns" link set lo up multicast on; done
ip -n "$nl" link set "$vl" up multicast on
ip -n "$nf" link set "$vf" up multicast on

now_ns() { date +%s%N; }
# event NAME: one line "NAME realtime_ns" in the session's events file (the judge's time base).
event() { echo "$1 $(now_ns)" >>"$sdir/events.txt"; }

node_opts=(--no-plots --peer-timeout 40)
# start_relay [PROFILE] [TAG]: teleop_delay in the leader's namespace.
start_relay() {
  local prof="${1:-$profile}" tag="${2:-}"
  ip netns exec "$nl" "$bin/teleop_delay" --profile "$prof" --leader-domain 0 --leader-dds fastdds \
    --follower-domain 1 --follower-dds cyclonedds --json "$sdir/delay$tag.json" -q --fifo 85 \
    >"$sdir/delay$tag.log" 2>&1 &
  relay_pid=$!; pids+=("$relay_pid")
}
start_follower() {
  local tag="${1:-}"; local logdir="${2:-$sdir/follower$tag}"
  ip netns exec "$nf" "$bin/teleop_follower" --config "$scenario" --dds cyclonedds --domain 1 --log "$logdir" \
    --duration "$session_s" --fifo 80 "${node_opts[@]}" >"$sdir/follower$tag.log" 2>&1 &
  follower_pid=$!; pids+=("$follower_pid")
}
start_leader() {
  local tag="${1:-}" dur="${2:-$session_s}"; local logdir="${3:-$sdir/leader$tag}"
  local drift=()
  [[ "$fault" == clock_slew_leader_* ]] && drift=(--clock-drift-ppm "$(sed -E 's/.*_([0-9.]+)ppm$/\1/' <<<"$fault")")
  ip netns exec "$nl" "$bin/teleop_leader" --config "$scenario" --dds fastdds --domain 0 --log "$logdir" \
    --duration "$dur" --fifo 80 "${node_opts[@]}" "${drift[@]}" >"$sdir/leader$tag.log" 2>&1 &
  leader_pid=$!; pids+=("$leader_pid")
}
start_recorder() {
  local file="${1:-$sdir/session.mcap}"
  ip netns exec "$nl" "$bin/teleop_record" --dds fastdds --domain 0 --dds2 cyclonedds --domain2 1 \
    --out "$file" >"$sdir/record.json" 2>"$sdir/record.log" &
  record_pid=$!; pids+=("$record_pid")
}
# wait_rc PID [TIMEOUT_S]: sets wrc to the exit code of PID (a child of this shell), or 124 when
# it had to be killed after the timeout.
wait_rc() {
  local p="$1" t="${2:-60}" i=0
  while kill -0 "$p" 2>/dev/null && [[ $i -lt $((t * 10)) ]]; do
    # a zombie child still answers kill -0: look at its state
    [[ "$(awk '{print $3}' "/proc/$p/stat" 2>/dev/null)" == Z ]] && break
    sleep 0.1; i=$((i + 1))
  done
  wrc=0
  if [[ $i -ge $((t * 10)) ]]; then kill -KILL "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; wrc=124; return; fi
  wait "$p" 2>/dev/null || wrc=$?
}
# Sleep until session time S (the epoch is learnt from the follower's "leader compatible" line:
# epoch = that instant + preroll, 1 s + Tbar_r + Tbar_s = 1.08 s; the judge uses the exact epoch
# from summary.json).
wait_session_time() {
  local s="$1" i=0
  while ! grep -q "leader compatible" "$sdir/follower.log" 2>/dev/null; do
    sleep 0.02; i=$((i + 1)); [[ $i -lt 3000 ]] || { echo "no handshake within 60 s" >&2; return 1; }
  done
  [[ -n "${compat_ns:-}" ]] || compat_ns=$(now_ns)
  local target=$((compat_ns + 1080000000 + ${s%.*} * 1000000000))
  local left=$(( (target - $(now_ns)) / 1000000 ))
  [[ $left -gt 0 ]] && sleep "$(awk -v m="$left" 'BEGIN{printf "%.3f", m/1000}')"
  return 0
}
# step_clock S: CLOCK_REALTIME += S seconds (clock_settime); unstep_clock undoes what is stepped.
clock_stepped=0
step_clock() {
  python3 -c 'import sys, time; time.clock_settime(time.CLOCK_REALTIME, time.clock_gettime(time.CLOCK_REALTIME) + float(sys.argv[1]))' "$1"
  clock_stepped=$(awk -v a="$clock_stepped" -v b="$1" 'BEGIN{print a + b}')
}
unstep_clock() {
  [[ "$clock_stepped" == 0 ]] && return 0
  step_clock "$(awk -v a="$clock_stepped" 'BEGIN{print -a}')"
}
stall() {  # stall PID SECONDS: SIGSTOP, sleep, SIGCONT
  event stop; kill -STOP "$1"; sleep "$2"; kill -CONT "$1"; event cont
}
finish() {  # stop the relay and the recorder, note the exit codes
  echo "leader $rc_l" >>"$sdir/rc.txt"; echo "follower $rc_f" >>"$sdir/rc.txt"
  kill -TERM "$relay_pid" 2>/dev/null || true
  wait_rc "$relay_pid" 10; echo "relay $wrc" >>"$sdir/rc.txt"
  kill -TERM "$record_pid" 2>/dev/null || true
  wait_rc "$record_pid" 20; echo "record $wrc" >>"$sdir/rc.txt"
  pids=()
}

run_fault() {
  fault="$1"
  sdir="$out/$fault"; rm -rf "$sdir"; mkdir -p "$sdir"; compat_ns=""
  : >"$sdir/events.txt"; : >"$sdir/rc.txt"
  local prof="$profile" logroot="$sdir"
  session_s=$session_default_s
  case "$fault" in
    cut_10) session_s=30 ;;
  esac
  case "$fault" in
    delay_step|loss_50|ge_bursts|cut_asym_1|dup_reorder|bandwidth_cap) prof="$out/profiles/$fault.yaml" ;;
    disk_full)
      # The nodes' folders and the recording on a 64 MiB tmpfs, filled up at the fault instant.
      mnt="$sdir/disk"; mkdir -p "$mnt"; mount -t tmpfs -o size=64m tmpfs "$mnt"; logroot="$mnt" ;;
  esac
  echo "$prof" >"$sdir/profile.txt"
  event start
  start_recorder "$logroot/session.mcap"
  start_relay "$prof"
  start_follower "" "$logroot/follower"
  start_leader "" "$session_s" "$logroot/leader"
  case "$fault" in
    baseline|delay_step|loss_50|ge_bursts|cut_asym_1|dup_reorder|bandwidth_cap) ;;
    disk_full)
      { wait_session_time "$at_s" || true; }; event fault
      dd if=/dev/zero of="$mnt/filler" bs=1M 2>/dev/null || true
      event full ;;
    kill_follower)
      { wait_session_time "$at_s" || true; }; event fault; kill -KILL "$follower_pid"; wait_rc "$follower_pid" 5
      echo "follower1 $wrc" >>"$sdir/rc.txt"
      sleep "$restart_after_s"; event restart
      mv "$sdir/follower.log" "$sdir/follower1.log"; mv "$sdir/follower" "$sdir/follower1"
      start_follower ;;
    kill_leader)
      { wait_session_time "$at_s" || true; }; event fault; kill -KILL "$leader_pid"; wait_rc "$leader_pid" 5
      echo "leader1 $wrc" >>"$sdir/rc.txt"
      sleep "$restart_after_s"; event restart
      mv "$sdir/leader.log" "$sdir/leader1.log"; mv "$sdir/leader" "$sdir/leader1"
      start_leader "" $((session_s - at_s - restart_after_s - 2)) ;;
    kill_relay)
      { wait_session_time "$at_s" || true; }; event fault; kill -KILL "$relay_pid"; wait_rc "$relay_pid" 5; echo "relay1 $wrc" >>"$sdir/rc.txt"
      sleep "$restart_after_s"; event restart
      mv "$sdir/delay.log" "$sdir/delay1.log"
      start_relay ;;
    cut_*)
      local d="${fault#cut_}"
      { wait_session_time "$at_s" || true; }; event fault; ip -n "$nf" link set "$vf" down
      sleep "$d"; ip -n "$nf" link set "$vf" up multicast on; event heal ;;
    stop_follower_*) { wait_session_time "$at_s" || true; }; event fault; stall "$follower_pid" "${fault#stop_follower_}" ;;
    stop_leader_*) { wait_session_time "$at_s" || true; }; event fault; stall "$leader_pid" "${fault#stop_leader_}" ;;
    clock_step_*)
      { wait_session_time "$at_s" || true; }; event fault; step_clock "${fault#clock_step_}"; event stepped ;;
  esac
  wait_rc "$leader_pid" 90; rc_l=$wrc
  wait_rc "$follower_pid" 60; rc_f=$wrc
  finish
  unstep_clock
  if [[ "$fault" == disk_full ]]; then
    df -k "$mnt" >"$sdir/df.txt" || true
    rm -f "$mnt/filler"
    cp -a "$mnt/." "$sdir/" 2>/dev/null || true
    umount "$mnt" || umount -l "$mnt" || true; mnt=""; rmdir "$sdir/disk" 2>/dev/null || true
  fi
  event end
  python3 "$judge" judge --fault "$fault" --session "$sdir" --record-exe "$bin/teleop_record" --at "$at_s" \
    >"$sdir/row.json" 2>"$sdir/judge.log" || echo "judge failed for $fault: $(tail -n 3 "$sdir/judge.log")" >&2
}

echo "fault campaign: ${#faults[@]} sessions of ${session_default_s} s, fault at session time ${at_s} s; output $out"
for f in "${faults[@]}"; do
  echo "--- $f ($(date -u +%H:%M:%S))"
  run_fault "$f"
done
# The table: the faults of this run, and rows an earlier run left in the same folder (--only adds to it).
rows=()
for f in "${all_faults[@]}"; do
  if [[ " ${faults[*]} " == *" $f "* || -s "$out/$f/row.json" ]]; then rows+=("$f"); fi
done
rc=0
python3 "$judge" table --out "$out" "${rows[@]}" || rc=$?
exit "$rc"
