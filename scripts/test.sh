#!/usr/bin/env bash
# Install, build, and run the whole test suite (ctest), ending with ctest's summary line.
# Extra arguments go to ctest (e.g. -L framework).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${ASCENTO_BUILD:-$root/build}
bash "$root/scripts/build.sh"
cd "$build"
# Two cores: two tests at a time; lockstep simulations hold a resource lock of their own.
ctest --output-on-failure -j2 --timeout 900 "$@"
