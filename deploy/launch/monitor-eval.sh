#!/usr/bin/env bash
# The monitors' labelled evaluation (docs/monitor.md, "Evaluation"), not part of the test suite:
# installs the Debian packages, builds teleop_monitor_eval and runs the suite on every core,
# writing runs.jsonl, totals.json and table.md into runs/monitor-eval-<date>/ (about 2.5 min on
# 2 cores). Extra arguments go to teleop_monitor_eval (see --help), e.g. --case NAME, --docs FILE.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash deploy/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$BUILD_DIR" --parallel "$(nproc)" --target teleop_monitor_eval
OUT=${OUT:-runs/monitor-eval-$(date +%Y%m%d-%H%M%S)}
LABEL="$(date +%Y-%m-%d), $(nproc)-core $(uname -m), load $(cut -d' ' -f1 /proc/loadavg) at start"
exec "$BUILD_DIR/sim/teleop_monitor_eval" -j "$(nproc)" --out "$OUT" --label "$LABEL" "$@"
