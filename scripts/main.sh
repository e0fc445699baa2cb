#!/usr/bin/env bash
# The main job: install, build, and run the stack headless with a short report.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${ASCENTO_BUILD:-$root/build}
bash "$root/scripts/build.sh"
export SKIP_DEFAULT_XML_FILE=1
exec "$build/bin/ascento" showcase --log-dir "$root/log/showcase"
