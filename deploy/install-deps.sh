#!/usr/bin/env bash
# Installs every Debian package the project needs. Idempotent and non-interactive:
# does nothing (no apt-get update either) when all packages are already present.
set -euo pipefail

# Profiles: "full" (default) = everything the test suite needs; "build" = only what
# building the executables needs (the container image's build stage).
PROFILE=${TELEOP_DEPS_PROFILE:-full}
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libspdlog-dev libfmt-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  cyclonedds-dev cyclonedds-tools
  libzstd-dev liblz4-dev libmatio-dev libspnav-dev libevdev-dev
  gnuplot-nox
  libboost-dev libjs-chart.js
)
if [ "$PROFILE" = "full" ]; then
  PACKAGES+=(
    git libgtest-dev libgmock-dev libbenchmark-dev
    iproute2 procps psmisc util-linux socat openssl
    gcc-avr avr-libc binutils-avr
    clang libclang-rt-14-dev
  )
fi
# Components may list extra test-time packages, one per line, in deploy/packages/*.txt.
[ "$PROFILE" = "full" ] || shopt -s nullglob
for f in "$(dirname "$0")"/packages/*.txt; do
  [ "$PROFILE" = "full" ] || break
  [ -f "$f" ] || continue
  while read -r p _; do
    case "$p" in ""|\#*) continue ;; esac
    PACKAGES+=("$p")
  done < "$f"
done

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
