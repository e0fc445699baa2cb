#!/usr/bin/env bash
# Installs what is missing, then configures and builds everything into build/ (or $ASCENTO_BUILD).
# Extra arguments go to CMake's configure step (e.g. -DASCENTO_SANITIZE=ON).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${ASCENTO_BUILD:-$root/build}
bash "$root/scripts/setup.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DASCENTO_ONLY= "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
# The MCAP interoperability test's npm packages (exact versions from the committed lock file).
bash "$root/test/interop/npm_setup.sh" "$build/interop_node" >/dev/null
