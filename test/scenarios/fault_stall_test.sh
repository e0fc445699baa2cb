#!/usr/bin/env bash
# A stall shorter than the supervisor's wall bound is no fault in lockstep: estimator_stall.yaml
# (the estimator stopped for 0.5 s of wall time before the 1.5 s step) runs the same trajectory,
# the simulator's state hash, as the same file without its stop event.
#   fault_stall_test.sh BIN_DIR SOURCE_DIR
set -uo pipefail
bin=$1
src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/fault-stall-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
hash_of() {
  grep -o '"state_hash": "[0-9a-f]*"' "$1"/*/log/simulator.log | grep -o '[0-9a-f]\{16\}'
}
file=$src/test/scenarios/estimator_stall.yaml
grep -q 'stop: estimator' "$file" || fail "$file has no stop event"
grep -v -e 'stop: estimator' -e '^  events:$' "$file" > "$work/no_stall.yaml"
"$bin/ascento" scenario run "$file" --out "$work/stall" > "$work/stall.txt" 2>&1 ||
  { cat "$work/stall.txt"; fail "estimator_stall did not pass"; }
grep -q 'stopped estimator' "$work/stall.txt" || { cat "$work/stall.txt"; fail "nothing was stopped"; }
"$bin/ascento" scenario run "$work/no_stall.yaml" --out "$work/plain" > "$work/plain.txt" 2>&1 ||
  { cat "$work/plain.txt"; fail "the run without the stall did not pass"; }
a=$(hash_of "$work/stall")
b=$(hash_of "$work/plain")
[ -n "$a" ] && [ -n "$b" ] || fail "no state hash in the simulator logs"
[ "$a" = "$b" ] || fail "the stalled run ran $a, the same run without the stall $b"
echo "PASS: the estimator stopped for 0.5 s before the 1.5 s step changes nothing ($a)"
