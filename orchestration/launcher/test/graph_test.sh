#!/usr/bin/env bash
# `ascento graph` on the sim deployment draws the architecture's topic graph, from what the nodes
# declare; docs/sim-graph.dot is what it draws today (regenerate both with
# `build/bin/ascento graph config/deployments/sim.yaml -o docs/sim-graph.dot` and `-o docs/sim-graph.svg`).
set -u
bin=$1
src=$2
fail() { echo "FAIL: $*"; exit 1; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
"$bin/ascento-graph" "$src/config/deployments/sim.yaml" -o "$work/sim.dot" 2>"$work/err" \
  || fail "ascento graph: $(cat "$work/err")"
dot=$(cat "$work/sim.dot")
edge() { grep -qF "\"$1\" -> \"$2\";" <<<"$dot" || fail "no edge $1 -> $2"; }
for t in imu wheel_state hip_state; do
  edge node:simulator "topic:$t"
  edge "topic:$t" node:estimator
done
edge node:simulator topic:tof
edge topic:tof node:jump
edge node:estimator topic:state_estimate
for c in lqr jump recovery; do
  edge topic:state_estimate "node:$c"
  edge "node:$c" "topic:ctrl/$c"
  edge "topic:ctrl/$c" node:supervisor
done
edge node:supervisor topic:actuator_command
edge topic:actuator_command node:simulator
edge node:supervisor topic:setpoint
edge topic:setpoint node:lqr
edge node:supervisor topic:robot_mode
edge topic:operator_command node:supervisor
grep -q 'topic:heartbeat' <<<"$dot" && fail "heartbeat drawn without --show heartbeat"
# Nothing but tests reads the simulator's ground truth.
grep -q '"topic:ground_truth" ->' <<<"$dot" && fail "a deployed node reads ground_truth"
grep -qF 'label="imu\nImu, 1000 Hz"' <<<"$dot" || fail "topic labels lack type and rate"
# A process that cannot describe itself is named with its file and line.
sed 's/executable: ascento_lqr/executable: ascento_no_such_node/' \
  "$src/config/deployments/sim.yaml" >"$work/bad.yaml"
if "$bin/ascento-graph" "$work/bad.yaml" >/dev/null 2>"$work/err"; then fail "a missing executable drew"; fi
grep -q "bad.yaml:[0-9]*: process lqr" "$work/err" || fail "error does not name the process: $(cat "$work/err")"
# The committed picture is what the tool draws.
diff -u "$src/docs/sim-graph.dot" "$work/sim.dot" >"$work/diff" \
  || fail "docs/sim-graph.dot is stale: $(head -40 "$work/diff")"
echo "graph_test: $(grep -c -- ' -> ' <<<"$dot") edges, as in docs/sim-graph.dot"
