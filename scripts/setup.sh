#!/usr/bin/env bash
# Installs every Debian package the build, the main job and the tests need.
# Idempotent: packages already present are not touched, and apt-get update runs once, only when
# something is missing.
set -euo pipefail

packages=(
  # toolchain and test frameworks
  build-essential cmake ninja-build pkg-config git python3 procps util-linux
  libgtest-dev libgmock-dev libbenchmark-dev
  # middleware and code generation
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  # the peer DDS implementation the latency benchmark compares against
  cyclonedds-tools
  # maths, physics, configuration
  libeigen3-dev libbullet-dev libyaml-cpp-dev
  # recording compression, systemd integration
  libzstd-dev liblz4-dev libsystemd-dev systemd
  # networking and CAN tooling
  iproute2 can-utils
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
echo "setup: all ${#packages[@]} packages present"
