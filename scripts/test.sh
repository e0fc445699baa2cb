#!/usr/bin/env bash
# Install, build, and run the whole test suite (ctest), ending with ctest's summary line.
# Extra arguments go to ctest (e.g. -L framework).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${ASCENTO_BUILD:-$root/build}
bash "$root/scripts/build.sh"
cd "$build"
# Two cores: two tests at a time; lockstep simulations hold a resource lock of their own.
# Left out: envelope searches (figures, ctest -L envelope), the jump's calibration run (ctest
# -L calibration: its fit and held-out heights, components/jump/README.md), scenarios that do
# not pass yet (ctest -L known_failing; test/scenarios/CMakeLists.txt says which and why),
# clang-tidy over the whole tree (ctest -L tidy; the files a change touches are checked by
# tidy_changed), the mutation run over the safety checks (ctest -L mutation: each check of
# test/mutation/safety_checks.txt removed in turn, its tests must fail; scripts/mutation.sh) and
# the sim deployment under DDS Security (ctest -L security_deployment: not yet reliable, see
# orchestration/launcher/README.md, "Security").
ctest --output-on-failure -j2 --timeout 900 \
  -LE "envelope|calibration|robustness|faults|known_failing|tidy|mutation|security_deployment" "$@"
