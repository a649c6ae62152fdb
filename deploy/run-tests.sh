#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs the Debian packages,
# configures, builds everything (including the benchmark programs and the firmware)
# and runs ctest. Usage: deploy/run-tests.sh [extra ctest args]
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
# Warnings are errors here (the suite is the project's gate); a user's own build keeps them
# as warnings (TELEOP_WARNINGS_AS_ERRORS defaults to OFF) so a newer compiler cannot block it.
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTELEOP_WARNINGS_AS_ERRORS=ON
cmake --build "$BUILD_DIR" --parallel "$(nproc)"
cd "$BUILD_DIR"
# DDS domains above 100 have their well-known ports (7400 + 250 d + 0..63: discovery and user
# traffic, multicast and per participant) in Linux's ephemeral range (32768-60999), where any
# socket bound to port 0 (a test's free UDP port, a participant's own socket) can take one first:
# once, a recorder's Cyclone participant on domain 110 could not bind 34901 ("address in use").
# For the run they are reserved from automatic assignment (explicit binds, as DDS makes, are
# unaffected) and the previous list is restored afterwards. Needs root; skipped with a note without.
reserved=/proc/sys/net/ipv4/ip_local_reserved_ports
if [[ -w $reserved ]]; then
  old_reserved=$(cat "$reserved")
  ranges=""
  for d in $(seq 101 232); do ranges+="${ranges:+,}$((7400 + 250 * d))-$((7400 + 250 * d + 63))"; done
  echo "${old_reserved:+$old_reserved,}$ranges" >"$reserved"
  trap 'echo "$old_reserved" >"$reserved"' EXIT
else
  echo "run-tests.sh: cannot write $reserved (not root): DDS ports of domains 101-232 not reserved" >&2
fi
# Every test must pass on its first run, except those labelled `flaky`: teleop_flaky() in their
# CMakeLists.txt states what fails and under which load, and they get up to three runs (each
# retry shows in the log). Both passes run, so one report lists every failure.
rc=0
ctest --output-on-failure --timeout 600 -LE flaky "$@" || rc=$?
ctest --output-on-failure --timeout 600 -L flaky --repeat until-pass:3 "$@" || rc=$?
exit $rc
