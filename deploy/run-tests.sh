#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs the Debian packages,
# configures, builds everything (including the benchmark programs and the firmware)
# and runs ctest. Usage: deploy/run-tests.sh [extra ctest args]
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$BUILD_DIR" --parallel "$(nproc)"
cd "$BUILD_DIR"
# A failing test is retried once: multi-process DDS tests on a 2-core VM are timing-sensitive
# (discovery, scheduling stalls); every retry shows in the log, so flakiness stays visible.
ctest --output-on-failure --timeout 600 --repeat until-pass:2 "$@"
