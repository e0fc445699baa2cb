#!/usr/bin/env bash
# The simulator node in lockstep with a stand-in controller in another process, both started by
# the launcher: a 10 s closed-loop run with sensor noise and an impulse at the top of the body
# gives the same trajectory hash twice (the second time with the other core loaded); another seed
# gives another hash; the robot stays up through the hit; a controller that stops answering is
# reported and ends the run with status 3 (never hung on, never silently replaced), or, with the
# drivers' watchdog modelled, the drives hold its last command for 20 ms and then go safe.
set -u
bin=$1
work=$(mktemp -d)
load_pid=
trap 'rm -rf "$work"; [ -n "$load_pid" ] && kill $load_pid 2>/dev/null' EXIT
fail() { echo "FAIL: $*"; exit 1; }

run() {  # NAME SEED DURATION -> the sim's JSON line on stdout, launcher status in $work/NAME.rc
  cat > "$work/$1.yaml" <<YAML
deployment:
  name: $1
  qos_variant: reliable
  processes:
    - name: controller
      executable: ascento_sim_standin
      config: [config/robot.yaml, config/controllers.yaml]
    - name: sim
      executable: ascento_sim
      after: [controller]
      ends_deployment: true
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml,
               sim/initial_states.yaml]
      params:
        simulator.seed: "$2"
        simulator.duration_s: "$3"
        simulator.lockstep.answer_timeout_s: "2"
        simulator.lockstep.expect_readers.wheel_state: "0"
        simulator.lockstep.expect_readers.hip_state: "0"
        # A 2 N s hit forward at the top of the body after 2 s; a 0.2 s IMU noise burst after 5 s.
        simulator.disturbances: "[{kind: impulse, start_s: 2.0, vector: [2.0, 0, 0], point_body_m: [0, 0, 0.11]},
                                  {kind: sensor_noise, sensor: imu, start_s: 5.0, duration_s: 0.2, magnitude: 0.05}]"
YAML
  "$bin/ascento-launch" "$work/$1.yaml" --log-dir "$work/$1" --quiet > "$work/$1.out" 2>&1
  echo $? > "$work/$1.rc"
  grep -o '{"sim_time_s".*}' "$work/$1/sim.log"
}
field() { echo "$1" | grep -o "\"$2\": \"\?[-0-9a-f.]*" | sed 's/.*: "\?//'; }

a=$(run a 1 10); [ "$(cat "$work/a.rc")" = 0 ] || { cat "$work/a.out" "$work/a/sim.log"; fail "run a exited $(cat "$work/a.rc")"; }
echo "run a (seed 1):            $a"
# The other core busy for the whole second run.
( while :; do :; done ) &
load_pid=$!
b=$(run b 1 10); kill $load_pid; load_pid=
[ "$(cat "$work/b.rc")" = 0 ] || { cat "$work/b.out"; fail "run b exited $(cat "$work/b.rc")"; }
echo "run b (seed 1, core loaded): $b"
c=$(run c 2 10); [ "$(cat "$work/c.rc")" = 0 ] || fail "run c exited $(cat "$work/c.rc")"
echo "run c (seed 2):            $c"

ha=$(field "$a" state_hash); hb=$(field "$b" state_hash); hc=$(field "$c" state_hash)
[ -n "$ha" ] || fail "no state hash"
[ "$ha" = "$hb" ] || fail "same seed, different trajectories: $ha vs $hb"
[ "$ha" != "$hc" ] || fail "different seeds, same trajectory: $ha"
[ "$(field "$a" steps)" = 10000 ] || fail "run a did not simulate 10000 steps"
max=$(field "$a" max_abs_theta_rad)
awk -v m="$max" 'BEGIN { exit !(m > 0.01 && m < 0.35) }' || fail "max |theta| $max: the hit did not show, or the robot fell"
[ "$(field "$a" body_contact_steps)" = 0 ] || fail "the body touched the ground"

# A controller that stops answering: the sim reports the missing step and ends with status 3.
( sleep 1.5; pkill -STOP -f "ascento_sim_standin.*$work/d" || true ) &
cat > "$work/d.yaml" <<YAML
deployment:
  name: d
  qos_variant: reliable
  processes:
    - {name: controller, executable: ascento_sim_standin, config: [config/robot.yaml, config/controllers.yaml],
       args: [--name, "standin-$work/d"]}
    - name: sim
      executable: ascento_sim
      after: [controller]
      ends_deployment: true
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml, sim/initial_states.yaml]
      params: {simulator.lockstep.answer_timeout_s: "1", simulator.lockstep.expect_readers.wheel_state: "0",
               simulator.lockstep.expect_readers.hip_state: "0"}
YAML
"$bin/ascento-launch" "$work/d.yaml" --log-dir "$work/d" --quiet > "$work/d.out" 2>&1
rc=$?
pkill -CONT -f "ascento_sim_standin.*$work/d" 2>/dev/null
grep -q "lockstep: no actuator_command answering step" "$work/d/sim.log" || { cat "$work/d.out"; fail "missing answer not reported"; }
[ $rc = 3 ] || fail "launcher exited $rc, want the sim's 3"
echo "stalled controller: $(grep -o 'lockstep: no actuator_command.*' "$work/d/sim.log")"
# The same stall with the drivers' watchdog modelled: the run goes on to its end, the drives
# hold the last command for the watchdog's 20 ms and then execute the safe command.
( sleep 1.5; pkill -STOP -f "ascento_sim_standin.*$work/w" || true ) &
# The launcher kills the stopped controller as a silent node after 2 s: not fatal here.
sed -e "s#$work/d#$work/w#" -e 's/name: d$/name: w/' -e 's/{name: controller,/{name: controller, fatal: false,/' \
    -e 's/answer_timeout_s: "1",/answer_timeout_s: "1", simulator.lockstep.missing_command: drivers_watchdog, simulator.duration_s: "6",/' \
    "$work/d.yaml" > "$work/w.yaml"
"$bin/ascento-launch" "$work/w.yaml" --log-dir "$work/w" --quiet > "$work/w.out" 2>&1
rc=$?
pkill -CONT -f "ascento_sim_standin.*$work/w" 2>/dev/null
[ $rc = 0 ] || { cat "$work/w.out" "$work/w/sim.log"; fail "drivers_watchdog run exited $rc"; }
w=$(grep -o '{"sim_time_s".*}' "$work/w/sim.log")
echo "stalled controller, drivers' watchdog: $(grep -o "drivers' watchdog: .*" "$work/w/sim.log")"
[ "$(field "$w" steps)" = 6000 ] || fail "the watchdog run did not step on to its end: $w"
at=$(echo "$w" | grep -o '"drivers_watchdog_safe_at_s": [0-9.]*' | sed 's/.*: //')
last=$(grep -o 'no actuator_command answering step [0-9]*' "$work/w/sim.log" | grep -o '[0-9]*$')
[ -n "$at" ] && [ -n "$last" ] || fail "no watchdog figure: $w"
# The last answered step is last-1; its command is stale once more than 20 ms old.
awk -v a="$at" -v l="$last" 'BEGIN { exit !(a * 1000 > l - 1 + 20 - 0.5 && a * 1000 < l - 1 + 21 + 0.5) }' ||
  fail "watchdog command from $at s, the last answer at step $((last - 1)): want 21 ms later"
# Its figures are the drivers': one source, kept equal here.
root=$(cd "$(dirname "$0")/../.." && pwd)
hw_timeout=$(grep -m1 'command_timeout_ms:' "$root/hardware/config/hardware.yaml" | grep -o '[0-9.]*' | head -1)
hw_damp=$(grep -m1 'safe_damping_nm_s_rad:' "$root/hardware/config/hardware.yaml" | grep -o '[0-9.]*' | head -1)
sim_wd=$(grep 'drivers_watchdog: {' "$root/config/simulator.yaml")
echo "$sim_wd" | grep -q "command_timeout_ms: $hw_timeout," || fail "simulator.yaml's watchdog timeout is not hardware.yaml's $hw_timeout ms"
echo "$sim_wd" | grep -q "safe_damping_nm_s_rad: $hw_damp}" || fail "simulator.yaml's hip damping is not hardware.yaml's $hw_damp"
# Real time: the same loop on the wall clock never runs ahead of it.
cat > "$work/rt.yaml" <<YAML
deployment:
  name: rt
  processes:
    - {name: controller, executable: ascento_sim_standin, config: [config/robot.yaml, config/controllers.yaml]}
    - name: sim
      executable: ascento_sim
      after: [controller]
      ends_deployment: true
      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml, sim/initial_states.yaml]
      params: {simulator.mode: realtime, simulator.duration_s: "2"}
YAML
"$bin/ascento-launch" "$work/rt.yaml" --log-dir "$work/rt" --quiet > "$work/rt.out" 2>&1 || fail "real-time run failed"
rt=$(grep -o '{"sim_time_s".*}' "$work/rt/sim.log")
echo "real time: $rt"
awk -v w="$(field "$rt" wall_s)" 'BEGIN { exit !(w >= 1.99) }' || fail "2 s simulated in less than 2 s of wall time"
[ "$(field "$rt" body_contact_steps)" = 0 ] || fail "fell over in real time"
echo PASS
