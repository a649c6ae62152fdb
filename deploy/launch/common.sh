# Shared by run-local.sh and run-netns.sh: locating the binaries, the summary table.
# shellcheck shell=bash

teleop_find_build() {
  local root="$1"
  for d in "${TELEOP_BUILD_DIR:-}" "$root/build" "$root/build/release" "$root/build-release"; do
    if [[ -n "$d" && -x "$d/leader/teleop_leader" && -x "$d/follower/teleop_follower" && -x "$d/delay_emulator/teleop_delay" ]]; then
      echo "$d"
      return 0
    fi
  done
  echo "teleop: no build with teleop_leader, teleop_follower and teleop_delay found (set TELEOP_BUILD_DIR, or run" \
       "cmake -S $root -B $root/build -G Ninja && cmake --build $root/build --target teleop_leader teleop_follower teleop_delay_app)" >&2
  return 1
}

# teleop_print_table OUT_DIR: the short table of a finished run (needs jq).
teleop_print_table() {
  local out="$1" f="$1/follower/summary.json" l="$1/leader/summary.json" d="$1/delay.json"
  if ! command -v jq >/dev/null; then echo "(jq not installed: see $out/*/summary.json)"; return 0; fi
  printf '\n%-34s %14s %14s\n' "" "follower" "leader"
  row() { printf '%-34s %14s %14s\n' "$1" "$(jq -r "$2" "$f" 2>/dev/null)" "$(jq -r "$2" "$l" 2>/dev/null)"; }
  row "sync error rms [m]"           '.sync_error_m.rms | .*10000|round/10000'
  row "sync error max [m]"           '.sync_error_m.max | .*10000|round/10000'
  row "sync error final [m]"         '.sync_error_m.final | .*10000|round/10000'
  row "one-way delay p50 [ms]"       '.node.one_way_delay_s.p50 | .*1e5|round/100'
  row "one-way delay p99 [ms]"       '.node.one_way_delay_s.p99 | .*1e5|round/100'
  row "configured delay [ms]"        '.node.one_way_delay_s.configured_s*1000'
  row "samples accepted"             '.node.accepted'
  row "rejects (total)"              '.node.rejects.total'
  row "  too late / duplicate / old" '"\(.node.rejects.too_late)/\(.node.rejects.duplicate_seq)/\(.node.rejects.old_seq)"'
  row "holds"                        '.node.holds'
  row "loop jitter p50/p99/max [us]" '"\(.node.loop.jitter_us.p50)/\(.node.loop.jitter_us.p99)/\(.node.loop.jitter_us.max|round)"'
  row "missed deadlines"             '.node.loop.missed_deadlines'
  row "torque max [Nm]"              '(.follower // .leader).max_abs_torque | .*100|round/100'
  row "torque variation [Nm/s]"      '(.follower // .leader).torque_variation_Nm_per_s | .*10|round/10'
  row "tip speed max [m/s]"          '(.follower // .leader).tip_speed_m_s.max | .*100|round/100'
  row "dissipation windows checked"  '"\(.monitor.checks.dissipation.windows_checked) of \(.monitor.checks.dissipation.assembled)"'
  row "  violated (episodes)"        '"\(.monitor.checks.dissipation.windows_violated) (\(.monitor.checks.dissipation.episodes))"'
  row "  skipped: lambda / uncoupled" '"\(.monitor.checks.dissipation.skipped.lambda_moving) / \(.monitor.checks.dissipation.skipped.uncoupled)"'
  row "bound radius [m] (violations)" '"\(.monitor.checks.bound.radius_m|.*10|round/10) (\(.monitor.checks.bound.episodes))"'
  row "chatter episodes (windows)"   '"\(.monitor.checks.chatter.episodes) (\(.monitor.checks.chatter.windows_checked))"'
  if [[ -f "$d" ]]; then
    echo
    jq -r '.channels[] | select(.sent > 0) | "relay \(.channel): sent \(.sent), lost \(.lost), delay p50 \(.delivered_delay_s.p50*1000|.*100|round/100) ms, p99 \(.delivered_delay_s.p99*1000|.*100|round/100) ms"' "$d"
  fi
  if [[ -s "$out/record.json" ]]; then
    jq -r '"recording: \(.files | join(", ")): \(.written) samples written of \(.received) received, \(.dropped) dropped (DDS reported \(.dds_lost) lost)"' "$out/record.json" 2>/dev/null || true
  fi
  echo
  echo "plots: $(ls "$out"/follower/*.png 2>/dev/null | tr '\n' ' ')"
  echo "output folder: $out"
}
