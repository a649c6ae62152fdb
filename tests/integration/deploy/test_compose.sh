#!/usr/bin/env bash
# The compose cycle on this machine: podman + podman-compose, local debootstrap base image,
# the image built from the suite's own build (ARTIFACTS=prebuilt), `up` with the
# dissertation's delays, checks on the follower's summary, the leader container killed and
# the follower's hold checked, `down`, networks removed.
# Usage: test_compose.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
SRC=$1
BUILD=$2
PROJECT=teleopci$$
OUT=$(mktemp -d /tmp/teleop-compose.XXXXXX)
IMAGE=localhost/teleop:ci
COMPOSE=(podman-compose -p "$PROJECT" -f "$SRC/deploy/docker-compose.yml")
log() { echo "[compose-test $(date +%T)] $*"; }

cleanup() {
  "${COMPOSE[@]}" down -t 2 >/dev/null 2>&1 || true
  # podman-compose 1.0.3 leaves its networks behind on `down`.
  for n in $(podman network ls --format '{{.Name}}' | grep "^${PROJECT}_" || true); do
    podman network rm -f "$n" >/dev/null 2>&1 || true
  done
  if [ "${failed:-0}" = 1 ]; then echo "kept the failed cycle's output in $OUT"; else rm -rf "$OUT"; fi
}
trap cleanup EXIT

# A failing cycle keeps its output folder and prints each container's whole log with
# timestamps, and the relay's statistics (it writes them when stopped): a first-attempt
# failure that its retry hides must still be diagnosable from the CI log.
fail() {
  failed=1
  log "FAIL: $*"
  podman stop -t 5 "${PROJECT}_delay_1" >/dev/null 2>&1 || true
  for svc in leader follower delay record; do
    echo "---- ${svc} (podman logs -t)"
    podman logs -t "${PROJECT}_${svc}_1" 2>&1 || true
  done
  echo "---- delay.json"
  cat "$OUT/delay.json" 2>/dev/null || echo "(none)"
  exit 1
}

if ! command -v podman >/dev/null || ! command -v podman-compose >/dev/null; then
  echo "SKIP: podman/podman-compose not installed (deploy/install-deps.sh installs them)"; exit 0
fi
if [ "$(id -u)" -ne 0 ]; then echo "SKIP: the compose test runs rootful podman (needs root)"; exit 0; fi

log "base image"
bash "$SRC/deploy/container/setup-podman.sh"
log "stage the suite's build"
rm -rf "$BUILD/stage"
cmake --install "$BUILD" --prefix "$BUILD/stage" --strip >/dev/null
if [ "$(cd "$SRC" && pwd)/build" != "$(cd "$BUILD" && pwd)" ]; then
  rm -rf "$SRC/build/stage"; mkdir -p "$SRC/build"; cp -a "$BUILD/stage" "$SRC/build/stage"
fi
log "image"
podman build -q -f "$SRC/deploy/Containerfile" --build-arg BASE=localhost/teleop-base:bookworm \
  --build-arg ARTIFACTS=prebuilt -t "$IMAGE" "$SRC" >/dev/null

chmod 777 "$OUT"
export TELEOP_IMAGE=$IMAGE TELEOP_OUT=$OUT TELEOP_DURATION=${TELEOP_COMPOSE_DURATION:-15}
# The spatial scenario with the operator at rest (/out is the containers' view of $OUT): this
# test is the deployment cycle and the hold, not tracking (tests/integration/node). With the
# scenario's first push at 5 s, the kill had to land before it, and it did not when the
# containers started slowly: on 2026-12-25 under load the kill came 6 s into the session, the
# leader was killed mid-push and the follower held 1.3 m from the leader's last state (sync
# error rms 0.58-0.61 m in 2 of 4 attempts: the test's timing failed, not the system).
python3 - "$SRC/sim/scenarios/spatial_rtsbt.yaml" "$OUT/scenario.yaml" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
rest, n = re.subn(r"\n  schedule:\n(    - .*\n)+", "\n  schedule: []  # at rest (test_compose.sh)\n", text)
if n != 1: sys.exit("test_compose.sh: no operator schedule found in " + sys.argv[1])
open(sys.argv[2], "w").write(rest)
PY
export TELEOP_SCENARIO=/out/scenario.yaml
log "up (duration ${TELEOP_DURATION} s)"
"${COMPOSE[@]}" up -d >/dev/null 2>&1

# The leader is killed a few seconds into the session. Wait until the follower's handshake is
# done (it says so once the leader's announce is compatible) and the leader's too: the leader's
# handshake needs the follower's first state through the relay, and its stream starts only then.
started=0
for _ in $(seq 1 120); do
  if podman logs "${PROJECT}_follower_1" 2>&1 | grep -q "leader compatible" &&
     podman logs "${PROJECT}_leader_1" 2>&1 | grep -q "follower compatible"; then started=1; break; fi
  sleep 1
done
[ "$started" = 1 ] || fail "leader and follower never both started a session"
# And until the leader's stream has reached the follower: its log.csv gets a row per instant
# with both sides' states, and goes to disk once a second. Both handshakes are not enough: in
# three first attempts on 2026-12-25 the follower had its handshake and then never got a leader
# state ("no state stream from the leader within 60 s"); a kill 3 s after the handshakes can come
# before the relay's reader on the leader's side has matched the leader's writer. Waiting for
# the stream makes the kill test the hold; a stream that never comes is its own failure below.
streaming=0
for _ in $(seq 1 60); do
  if [ "$(wc -l < "$OUT/follower/log.csv" 2>/dev/null || echo 0)" -ge 3 ]; then streaming=1; break; fi
  sleep 0.5
done
[ "$streaming" = 1 ] || fail "the leader's states did not reach the follower within 30 s of both handshakes"
sleep "${TELEOP_COMPOSE_RUN_S:-2}"
log "kill the leader container"
podman kill "${PROJECT}_leader_1" >/dev/null || { podman ps -a; fail "leader container not running"; }
# The follower ends its session at --duration and writes its summary.
for _ in $(seq 1 120); do
  [ -s "$OUT/follower/summary.json" ] && break
  sleep 1
done
[ -s "$OUT/follower/summary.json" ] || fail "no follower summary"
log "check the follower's summary"
python3 - "$OUT/follower/summary.json" <<'PY' || fail "the follower's summary"
import json, sys
s = json.load(open(sys.argv[1]))
node = s.get("node", {})
errors = []
sync = s["sync_error_m"]
# teleop_sim, same scenario and operator at rest, 15 s: rms 0.019 m, max 0.17 m (the start's offset).
if not (sync["rms"] == sync["rms"] and sync["rms"] < 0.1):
    errors.append(f"sync error rms {sync['rms']} not bounded below 0.1 m")
d = node.get("one_way_delay_s") or {}
p50 = d.get("p50") if isinstance(d, dict) else None
if p50 is None or not (0.25 <= p50 <= 0.40):
    errors.append(f"measured leader->follower delay p50 {p50} not about 0.3 s")
rejects = node.get("rejects", {})
# No malformed, duplicated or out-of-order sample may reach the follower. Too-late samples are
# the host being late, not the link: on this VM a loaded host stalls every process ~100 ms (README,
# known limits) and the follower rightly rejects what arrives beyond Tbar + margin. Allow 0.5 %.
bad = {k: v for k, v in rejects.items() if k not in ("total", "too_late") and v}
if bad:
    errors.append(f"rejects {bad}")
late, accepted = rejects.get("too_late", 0), node.get("accepted", 0)
if late > 0.005 * max(accepted, 1):
    errors.append(f"too-late samples {late} of {accepted} accepted (> 0.5 %)")
holds = node.get("holds")
if not holds:
    errors.append(f"no hold after the leader was killed (holds={holds})")
print(json.dumps({"sync_error_m": sync, "delay_s": d, "rejects": rejects, "accepted": accepted, "holds": holds}))
if errors:
    print("FAIL: " + "; ".join(errors)); sys.exit(1)
print("PASS: compose cycle")
PY
log "down"
"${COMPOSE[@]}" down -t 2 >/dev/null 2>&1
# The record service closed its file on SIGTERM: an indexed MCAP holding both domains' states.
log "check the recording"
[ -s "$OUT/session.mcap" ] || fail "no session.mcap from the record service"
"$BUILD/tools/teleop_record/teleop_record" --export csv "$OUT/session.mcap" --out "$OUT/csv" > "$OUT/export.json"
python3 - "$OUT/export.json" <<'PY' || fail "the recording"
import json, sys
e = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
rows = e.get("rows", {})
need = [t for t in rows if t.endswith("rt/teleop/leader/state")]
print(json.dumps({"recovered": e.get("recovered"), "tables": len(rows), "leader_state_rows": [rows[t] for t in need]}))
if e.get("recovered") or len(need) != 2 or min(rows[t] for t in need) < 1000:
    print("FAIL: the recording is not a clean file with the leader's states on both domains"); sys.exit(1)
print("PASS: recording")
PY
left=$(podman network ls --format '{{.Name}}' | grep -c "^${PROJECT}_" || true)
for n in $(podman network ls --format '{{.Name}}' | grep "^${PROJECT}_" || true); do podman network rm -f "$n" >/dev/null; done
log "networks left by compose down: $left (removed)"
