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
# Every test must pass on its first run, except those labelled `flaky`: teleop_flaky() in their
# CMakeLists.txt states what fails and under which load, and they get up to three runs (each
# retry shows in the log). Both passes run, so one report lists every failure.
rc=0
ctest --output-on-failure --timeout 600 -LE flaky "$@" || rc=$?
ctest --output-on-failure --timeout 600 -L flaky --repeat until-pass:3 "$@" || rc=$?
exit $rc
