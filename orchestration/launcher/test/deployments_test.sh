#!/usr/bin/env bash
# Every deployment in config/deployments parses and names executables this build has; their
# systemd units pass systemd-analyze verify; and no component deployed in them reads ground_truth
# (the simulator's truth is for tests only: a component that used it would look good in the sim
# and fail on the robot).
set -u
bin=$1
src=$2
fail() { echo "FAIL: $*"; exit 1; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
n=0
for f in "$src"/config/deployments/*.yaml; do
  out=$("$bin/ascento-launch" "$f" --print 2>&1) || fail "$(basename "$f"): $out"
  echo "$(basename "$f"): $(echo "$out" | wc -l) processes"
  "$bin/ascento-launch" "$f" --systemd-units "$work/$(basename "$f" .yaml)" >/dev/null || fail "units for $f"
  v=$(SYSTEMD_UNIT_PATH="$work/$(basename "$f" .yaml):" systemd-analyze verify "$work/$(basename "$f" .yaml)"/* 2>&1)
  [ -z "$v" ] || fail "systemd-analyze on $(basename "$f"): $v"
  # Node types the deployment runs, and the stand-ins that must never be deployed.
  echo "$out" | grep -q "ascento_sim_standin\|closed_loop_rogue\|launch_test_process" && fail "$f deploys a test stand-in"
  n=$((n + 1))
done
[ $n -ge 5 ] || fail "expected the demo, sim, sim-composed, robot and operator deployments (found $n)"
# Sources of deployable nodes: nothing but the simulator's own node touches ground_truth, and that
# one only publishes it.
readers=$(grep -rln 'subscribe<msg::GroundTruth>\|subscribe<ascento::msg::GroundTruth>' \
  "$src/components" "$src/hardware" "$src/sim/node/sim_node.cpp" --include='*.cpp' | grep -v '/test/' || true)
[ -z "$readers" ] || fail "components subscribe to ground_truth: $readers"
echo PASS
