#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: installs the Debian packages, builds the
# node executables, then runs leader (Fast DDS) + delay emulator + follower (Cyclone DDS)
# as three processes with the dissertation's delays (T_r = 0.3 s, T_s = 0.4 s), and ends
# with a printed summary and the plots.
# Usage: deploy/run-main.sh [launcher options, see deploy/launch/run-local.sh --help]
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$BUILD_DIR" --parallel "$(nproc)" \
  --target teleop_leader teleop_follower teleop_delay_app teleop_sim_app teleop_record_app
BUILD_DIR="$BUILD_DIR" exec bash deploy/launch/run-local.sh "$@"
