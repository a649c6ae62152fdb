#!/usr/bin/env bash
# Makes podman usable for the compose test on a machine without a registry or a
# Docker engine: rootful podman + runc, raised ulimits (DDS_NOTES), and a local
# Debian 12 base image built by debootstrap (tagged localhost/teleop-base:bookworm).
# Idempotent: does nothing that is already done.
set -euo pipefail

CONF=/etc/containers/containers.conf
if ! grep -q 'teleop' "$CONF" 2>/dev/null; then
  mkdir -p /etc/containers
  cat >> "$CONF" <<'CONF'
# teleop: rootful podman with runc (crun/systemd pieces are absent here)
[containers]
default_ulimits = ["nofile=20000:20000", "nproc=32768:32768"]
[engine]
runtime = "runc"
CONF
fi
# Short-name resolution must never try a registry.
if [ ! -f /etc/containers/registries.conf.d/teleop.conf ]; then
  mkdir -p /etc/containers/registries.conf.d
  printf 'unqualified-search-registries = []\nshort-name-mode = "disabled"\n' \
    > /etc/containers/registries.conf.d/teleop.conf
fi

IMAGE=${TELEOP_BASE_IMAGE:-localhost/teleop-base:bookworm}
if podman image exists "$IMAGE"; then
  echo "setup-podman: $IMAGE present"
  exit 0
fi
# The mirror apt already uses on this machine (no other network is reachable).
MIRROR=$(cat /etc/apt/sources.list /etc/apt/sources.list.d/*.sources 2>/dev/null \
  | sed -nE 's/^(URIs:[[:space:]]*|deb[[:space:]]+)(https?:[^[:space:]]*debian)[[:space:]/]*$/\2/p; s/^deb[[:space:]]+(https?:[^[:space:]]*debian)[[:space:]].*/\1/p' \
  | grep -v security | sed -n 1p || true)
MIRROR=${MIRROR:-http://deb.debian.org/debian}
ROOT=$(mktemp -d /tmp/teleop-rootfs.XXXXXX)
trap 'rm -rf "$ROOT"' EXIT
echo "setup-podman: debootstrap bookworm from $MIRROR"
debootstrap --variant=minbase bookworm "$ROOT" "$MIRROR" > /tmp/teleop-debootstrap.log 2>&1 \
  || { tail -20 /tmp/teleop-debootstrap.log; exit 1; }
tar -C "$ROOT" -c . | podman import - "$IMAGE" >/dev/null
echo "setup-podman: imported $IMAGE"
