#!/usr/bin/env bash
# One deployment split across two hosts: two network namespaces joined by a veth pair, unicast
# discovery (initial peers, multicast off). pong runs on host a, ping on host b; ping's launcher
# waits for pong's heartbeat across the link, then ping's samples cross and pong's answers come
# back. The veth counters show the traffic crossed the pair, and that none of it was multicast.
set -u
bin=$1
src=$2
tag=asc$$
ns_a=${tag}a ns_b=${tag}b
fail() { echo "FAIL: $*"; exit 1; }
cleanup() {
  ip netns pids "$ns_a" 2>/dev/null | xargs -r kill -9 2>/dev/null
  ip netns pids "$ns_b" 2>/dev/null | xargs -r kill -9 2>/dev/null
  ip netns del "$ns_a" 2>/dev/null; ip netns del "$ns_b" 2>/dev/null
  rm -rf "$work"
}
work=$(mktemp -d)
trap cleanup EXIT
[ "$(id -u)" = 0 ] || fail "needs root to create network namespaces"
ip netns add "$ns_a" || fail "ip netns add"
ip netns add "$ns_b" || fail "ip netns add"
ip link add "${tag}va" type veth peer name "${tag}vb" || fail "veth"
ip link set "${tag}va" netns "$ns_a"
ip link set "${tag}vb" netns "$ns_b"
for ns in "$ns_a" "$ns_b"; do
  ip netns exec "$ns" sysctl -qw net.ipv6.conf.all.disable_ipv6=1
  ip netns exec "$ns" ip link set lo up
done
ip netns exec "$ns_a" ip addr add 10.231.0.1/24 dev "${tag}va"
ip netns exec "$ns_b" ip addr add 10.231.0.2/24 dev "${tag}vb"
ip netns exec "$ns_a" ip link set "${tag}va" up
ip netns exec "$ns_b" ip link set "${tag}vb" up

cat > "$work/split.yaml" <<YAML
deployment:
  name: split
  discovery: {mode: initial_peers, peers: [10.231.0.1, 10.231.0.2]}
  processes:
    - {name: pong, executable: ascento_pong, host: a}
    - {name: ping, executable: ascento_ping, host: b, after: [pong], ends_deployment: true,
       params: {ping.count: "1000"}, ready_timeout_s: 30}
YAML

stat() { ip netns exec "$1" cat "/sys/class/net/$2/statistics/$3"; }
rx0=$(stat "$ns_a" "${tag}va" rx_packets); tx0=$(stat "$ns_a" "${tag}va" tx_packets)
mc0=$(stat "$ns_a" "${tag}va" multicast); mcb0=$(stat "$ns_b" "${tag}vb" multicast)

ip netns exec "$ns_a" "$bin/ascento-launch" "$work/split.yaml" --host a --log-dir "$work/a" > "$work/a.out" 2>&1 &
la=$!
ip netns exec "$ns_b" "$bin/ascento-launch" "$work/split.yaml" --host b --log-dir "$work/b" > "$work/b.out" 2>&1 &
lb=$!
for i in $(seq 1 600); do kill -0 $lb 2>/dev/null || break; sleep 0.1; done
kill -0 $lb 2>/dev/null && { cat "$work/b.out"; fail "host b's deployment did not end in 60 s"; }
wait $lb; rc_b=$?
kill -INT $la; wait $la; rc_a=$?
echo "--- host a"; cat "$work/a.out"; echo "--- host b"; cat "$work/b.out"

[ $rc_b = 0 ] || fail "host b's launcher exited $rc_b"
[ $rc_a = 0 ] || fail "host a's launcher exited $rc_a"
grep -q "pong is ready (heartbeat, remote)" "$work/b.out" || fail "host b did not see pong's heartbeat"
grep -q '"round_trips": 1000, "answered": 1100, "content_errors": 0, "order_errors": 0' "$work/b.out" \
  || fail "ping did not complete its round trips"
grep -q "multicast" "$work/a/dds_profiles.xml" && fail "generated profiles mention multicast"
rx=$(( $(stat "$ns_a" "${tag}va" rx_packets) - rx0 )); tx=$(( $(stat "$ns_a" "${tag}va" tx_packets) - tx0 ))
mc=$(( $(stat "$ns_a" "${tag}va" multicast) - mc0 )); mcb=$(( $(stat "$ns_b" "${tag}vb" multicast) - mcb0 ))
echo "veth on host a: received $rx packets, sent $tx, multicast received $mc (host b: $mcb)"
[ $rx -ge 1100 ] || fail "fewer packets crossed to host a ($rx) than pings were sent"
[ $tx -ge 1100 ] || fail "fewer packets crossed to host b ($tx) than answers were sent"
[ $mc = 0 ] && [ $mcb = 0 ] || fail "multicast crossed the link ($mc, $mcb)"

# The stack split the same way: the simulator on host a, the controllers on host b, in lockstep.
cat > "$work/stack.yaml" <<YAML
deployment:
  name: stack
  qos_variant: reliable
  discovery: {mode: initial_peers, peers: [10.231.0.1, 10.231.0.2]}
  processes:
    - {name: estimator, executable: ascento_estimator, host: b, config: [config/robot.yaml, config/controllers.yaml]}
    - {name: lqr, executable: ascento_lqr, host: b, config: [config/robot.yaml, config/controllers.yaml]}
    - {name: supervisor, executable: ascento_supervisor, host: b, config: [config/robot.yaml, config/controllers.yaml],
       params: {supervisor.setpoint.enable_on_start: "true"}}
    - name: simulator
      executable: ascento_sim
      host: a
      after: [estimator, lqr, supervisor]
      ends_deployment: true
      ready_timeout_s: 60
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml, sim/initial_states.yaml]
      params: {simulator.duration_s: "2"}
YAML
rx0=$(stat "$ns_a" "${tag}va" rx_packets)
ip netns exec "$ns_b" "$bin/ascento-launch" "$work/stack.yaml" --host b --log-dir "$work/sb" > "$work/sb.out" 2>&1 &
lb=$!
ip netns exec "$ns_a" "$bin/ascento-launch" "$work/stack.yaml" --host a --log-dir "$work/sa" > "$work/sa.out" 2>&1
rc_a=$?
kill -INT $lb; wait $lb
echo "--- stack, host a"; cat "$work/sa.out" | grep -v "^\[simulator\] \[" | tail -5
[ $rc_a = 0 ] || { cat "$work/sb.out"; fail "the split stack's simulator side exited $rc_a"; }
run=$(grep -o '{"sim_time_s".*}' "$work/sa/simulator.log")
echo "split stack: $run"
echo "$run" | grep -q '"steps": 2000,' || fail "not every step answered across the link"
echo "$run" | grep -q '"body_contact_steps": 0,' || fail "the robot fell"
rx=$(( $(stat "$ns_a" "${tag}va" rx_packets) - rx0 ))
echo "veth on host a received $rx packets during the split run"
[ $rx -ge 2000 ] || fail "fewer packets than steps crossed to the simulator's host"
echo PASS
