#!/usr/bin/env bash
# Installs every Debian package the build, the main job and the tests need, and the extra ones
# given as arguments (scripts/fuzz.sh asks for clang's).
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
  gnuplot-nox  # scenario plots (PNG through the pngcairo terminal)
  graphviz     # `ascento graph` renders deployments with dot
  clang-format  # the format check (scripts/check_format.sh, ctest format_check)
  clang-tidy  # static checks (.clang-tidy; scripts/tidy.sh, ctest tidy_changed and -L tidy)
  # recording compression, systemd integration
  libzstd-dev liblz4-dev libsystemd-dev systemd
  # networking and CAN tooling; QEMU and busybox boot a kernel with a real CAN stack for the
  # hardware tests (this machine's own kernel has none)
  iproute2 can-utils qemu-system-x86 busybox-static
  # the operator bridge (ascento bridge): WebSocket/HTTP and JSON; the console's browser tests
  libboost1.74-dev nlohmann-json3-dev chromium
  # ascento teleop: game controllers (SDL2's GameController API), the SpaceMouse (libspnav)
  libsdl2-dev libspnav-dev
  "$@"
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
# Node.js and npm bundle the operator console and run the MCAP interoperability test. A machine may carry a Node.js build of its
# own that bundles npm; Debian's npm package would conflict with it, so install only if absent.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "setup: installing nodejs npm"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi

# The Debian kernel (vmlinuz and CAN modules) that the QEMU CAN test boots; kept in
# /var/cache/ascento, never installed on the host.
bash "$(dirname "$0")/../hardware/qemu/prepare.sh" kernel >/dev/null

echo "setup: all ${#packages[@]} packages present, node $(node --version), kernel for the CAN tests ready"
