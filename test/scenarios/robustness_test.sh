#!/usr/bin/env bash
# The robustness runner end to end, on the small fixed set CI affords: SCENARIOS x DRAWS draws of
# the simulated robot around robot.yaml, run as two shards and merged; every draw passes its safety
# and task criteria; a draw repeated alone with --draw, its operator's process stalled again and
# again, is the same trajectory (the simulator's state hash) as in the sweep; two draws are not
# (the model error reaches the physics).
#   robustness_test.sh BIN_DIR SOURCE_DIR DRAWS SCENARIO...
set -uo pipefail
bin=$1
src=$2
draws=$3
shift 3
work=$(mktemp -d "${TMPDIR:-/tmp}/scenario-robustness-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

files=()
for s in "$@"; do files+=("$src/test/scenarios/$s.yaml"); done
for k in 1 2; do
  "$bin/ascento" scenario robustness "${files[@]}" --draws "$draws" --seed 1 --shard "$k/2" \
    --out "$work/out" --json "$work/shard$k.json" --keep --no-progress > "$work/shard$k.txt" 2>&1
  rc=$?
  cat "$work/shard$k.txt"
  [ "$rc" = 0 ] || fail "shard $k/2 exited with $rc"
done
"$bin/ascento" scenario merge "$work/shard1.json" "$work/shard2.json" --json "$work/sweep.json" \
  > "$work/merged.txt" 2>&1
rc=$?
cat "$work/merged.txt"
[ "$rc" = 0 ] || fail "merge exited with $rc"
for s in "$@"; do
  grep -Eq "^$s +$draws/$draws +draws pass" "$work/merged.txt" ||
    fail "the merged report does not show $s passing $draws of $draws draws"
done
runs=$(grep -c '"index":' "$work/sweep.json")
[ "$runs" = $(($# * draws)) ] || fail "the merged sweep holds $runs runs, not $(($# * draws))"
# A shard alone is incomplete, and merge says so.
"$bin/ascento" scenario merge "$work/shard1.json" > "$work/half.txt" 2>&1 &&
  fail "merge of one shard of two passed"
grep -q "draws missing" "$work/half.txt" || fail "merge of one shard does not name missing draws"

hash_of() {
  grep -o '"state_hash": "[0-9a-f]*"' "$1/log/simulator.log" | grep -o '[0-9a-f]\{16\}'
}
first=$1
h0=$(hash_of "$work/out/$first/draw-0")
h1=$(hash_of "$work/out/$first/draw-1")
[ -n "$h0" ] && [ -n "$h1" ] || fail "no state hash in the draws' simulator logs"
[ "$h0" != "$h1" ] || fail "draws 0 and 1 of $first ran the same trajectory ($h0)"
# Repeated alone with its scripted operator stopped for 20 ms every 30 ms (SIGSTOP, SIGCONT), as
# a loaded machine deschedules a process: the supervisor waits for each step's operator_command,
# so a late operator stalls the loop and never moves the run by a step.
stall_operator() {
  local log=$1 pid="" stops=0
  for _ in $(seq 200); do
    pid=$(grep -o 'started operator (pid [0-9]*)' "$log" 2>/dev/null | grep -o '[0-9]*' | tail -1)
    [ -n "$pid" ] && break
    sleep 0.05
  done
  [ -n "$pid" ] || { echo 0; return; }
  while kill -STOP "$pid" 2>/dev/null; do
    stops=$((stops + 1))
    sleep 0.02
    kill -CONT "$pid" 2>/dev/null
    sleep 0.01
  done
  echo "$stops"
}
stall_operator "$work/again/$first/draw-1/log/launch.log" > "$work/stops.txt" &
staller=$!
"$bin/ascento" scenario robustness "$src/test/scenarios/$first.yaml" --draws "$draws" --seed 1 \
  --draw 1 --out "$work/again" --keep --no-progress > "$work/again.txt" 2>&1
rc=$?
wait "$staller"
stops=$(cat "$work/stops.txt")
[ "$rc" = 0 ] || { cat "$work/again.txt"; fail "draw 1 of $first alone did not pass"; }
[ "$stops" -ge 20 ] || fail "the operator of the repeated draw was stopped $stops times, not >= 20"
again=$(hash_of "$work/again/$first/draw-1")
[ "$again" = "$h1" ] ||
  fail "draw 1 of $first alone, its operator stopped $stops times, ran $again, in the sweep $h1"
echo "PASS: $# scenarios x $draws draws in two shards, merged; draw 1 repeats alone ($h1), its"
echo "      operator stopped and continued $stops times"
