#!/usr/bin/env bash
# A lockstep run's trajectory does not depend on how fast it runs: jump_onto_step (a run-up, a
# jump onto the step triggered by the ToF, an operator event on a mode change) in the CI
# scenarios' single-process deployment, as fast as the machine allows, then paced at real time
# (simulator.lockstep.max_rate_factor 1), then as fast as possible with both cores busy: the same
# simulator state hash each time, every run passing its criteria.
set -uo pipefail
bin=$1
src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/scenario-pace-test.XXXXXX")
load_pids=()
cleanup() { for p in "${load_pids[@]}"; do kill "$p" 2>/dev/null; done; rm -rf "$work"; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }

# NAME [SIM_PARAMS]: runs the scenario, prints "hash rtf".
run() {
  sed -e "s/^  name: jump_onto_step/  name: $1/" "$src/test/scenarios/jump_onto_step.yaml" > "$work/$1.yaml"
  [ -n "${2:-}" ] && printf '  sim_params: {%s}\n' "$2" >> "$work/$1.yaml"
  "$bin/ascento" scenario run "$work/$1.yaml" --out "$work/out" --no-progress > "$work/$1.txt" 2>&1 ||
    { cat "$work/$1.txt"; fail "$1 did not pass"; }
  local log="$work/out/$1/log/simulator.log"
  local hash rtf
  hash=$(grep -o '"state_hash": "[0-9a-f]*"' "$log" | grep -o '[0-9a-f]\{16\}')
  rtf=$(grep -o '"real_time_factor": [0-9.]*' "$log" | grep -o '[0-9.]*$')
  [ -n "$hash" ] || fail "$1: no state hash in $log"
  echo "$hash $rtf"
}

read -r fast fast_rtf < <(run fast)
echo "as fast as possible: hash $fast, real-time factor $fast_rtf"
read -r paced paced_rtf < <(run paced '"simulator.lockstep.max_rate_factor": "1"')
echo "paced at real time:  hash $paced, real-time factor $paced_rtf"
awk -v r="$paced_rtf" 'BEGIN { exit !(r <= 1.02) }' || fail "the paced run ran at $paced_rtf x"
[ "$paced" = "$fast" ] || fail "paced at real time the trajectory differs ($paced, $fast)"
for _ in 1 2; do (while :; do :; done) & load_pids+=($!); done
read -r loaded loaded_rtf < <(run loaded)
echo "both cores busy:     hash $loaded, real-time factor $loaded_rtf"
[ "$loaded" = "$fast" ] || fail "under load the trajectory differs ($loaded, $fast)"
echo "PASS: the same trajectory at ${fast_rtf}x, ${paced_rtf}x and ${loaded_rtf}x"
