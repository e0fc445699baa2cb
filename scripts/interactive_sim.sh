#!/usr/bin/env bash
# Drive the simulated robot yourself: installs and builds (as scripts/main.sh), then runs the
# simulator and the stack paced to real time with `ascento bridge` serving the operator console
# (config/deployments/sim-interactive.yaml). Prints the console's address; Ctrl-C stops it all.
#   bash scripts/interactive_sim.sh                  # http://127.0.0.1:8765/?token=...
#   ASCENTO_BRIDGE_BIND=0.0.0.0 bash scripts/interactive_sim.sh   # reachable from the network
# Foxglove Studio or Lichtblick: Open connection, Foxglove WebSocket, ws://HOST:8765
# (watching; add ?token=... to publish).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${ASCENTO_BUILD:-$root/build}
[ "${ASCENTO_SKIP_BUILD:-0}" = 1 ] || bash "$root/scripts/build.sh"
export SKIP_DEFAULT_XML_FILE=1
export ASCENTO_BRIDGE_TOKEN=${ASCENTO_BRIDGE_TOKEN:-$(od -An -N16 -tx1 /dev/urandom | tr -d ' \n')}
port=${ASCENTO_BRIDGE_PORT:-8765}
host=${ASCENTO_BRIDGE_BIND:-127.0.0.1}
[ "$host" = 0.0.0.0 ] && host=$(hostname -I 2>/dev/null | awk '{print $1}')
echo "operator console: http://${host:-127.0.0.1}:$port/?token=$ASCENTO_BRIDGE_TOKEN"
echo "watch only:       http://${host:-127.0.0.1}:$port/   (Foxglove: ws://${host:-127.0.0.1}:$port)"
cd "$root"
exec "$build/bin/ascento" launch config/deployments/sim-interactive.yaml
