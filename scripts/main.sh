#!/usr/bin/env bash
# The main job: install, build, and run the showcase scenario (test/scenarios/showcase.yaml:
# stand up, balance, drive, turn, jump) against the Bullet simulator headless, printing its report.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${ASCENTO_BUILD:-$root/build}
bash "$root/scripts/build.sh"
export SKIP_DEFAULT_XML_FILE=1
exec "$build/bin/ascento" scenario run "$root/test/scenarios/showcase.yaml" --out "$root/log/scenarios"
