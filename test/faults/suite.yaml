# The fault-injection suite: every process of the split sim deployment killed (SIGKILL) and
# stopped (SIGSTOP, for longer than every wall bound) in three phases of the robot's motion, in
# lockstep, each fault landing before a given step (the simulator stops itself there), so each
# outcome repeats. Run: `ascento scenario faults test/faults/suite.yaml` (ctest label `faults`);
# the table it prints is docs/faults.md. Reactions are judged by the suite (orchestration/
# scenario/include/ascento/scenario/faults.hpp): `safe` within the process's steps of the
# fault, or `unchanged` (the phase's trajectory hash without the fault).
faults:
  description: >
    Each process of the fully split sim deployment (config/deployments/sim.yaml) is killed
    (SIGKILL) and, separately, stopped (SIGSTOP for 3 s of wall time: past the supervisor's 2 s
    lockstep bound and the launcher's 2 s silent-node bound, which then kills it) before one
    step of each phase: balancing at standstill, the flight phase of a 0.40 m jump, and the
    middle of a stand-up from sitting. The deployment respawns nothing (in lockstep a process
    that comes back at a step the machine's load decides would make the run unrepeatable).
  stop_for_s: 3
  max_travel_m: 0.5
  rest_speed_m_s: 0.05
  # Phase times from the healthy runs: the jump lifts off at 2.19 s, its apex (0.405 m) is at
  # 2.41 s, it lands at about 2.75 s (2.30 s: rising, the wheels 0.31 m up); the stand-up runs
  # from 2.0 to 2.86 s (2.40 s: the body at -41 deg of the -67 it started from).
  phases:
    - {name: balancing, scenario: test/faults/balancing.yaml, at_s: 1.5}
    - {name: jump flight, scenario: test/faults/jump.yaml, at_s: 2.30}
    - {name: standing up, scenario: test/faults/stand_up.yaml, at_s: 2.40}
  signals: [kill, stop]
  processes:
    - name: estimator
      safe_within_steps: 10
      expect: {balancing: safe, jump flight: safe, standing up: safe}
      why: >
        every controller needs the estimate. In lockstep the step of the fault waits for its
        estimate until the supervisor's wall bound (fusion.lockstep_timeout_s, 2 s) runs out,
        and that step and every later one is answered with the safe command; on the robot the
        bound is 20 ms (realtime_timeout_s) and clock ticks without an estimate are counted
        (estimate_stale_steps, 5). 10 steps: actuators safe within 10 ms of the fault being
        detectable.
    - name: lqr
      safe_within_steps: 10
      expect:
        balancing: safe
        jump flight:
          reaction: safe
          within_steps: 450
          why: >
            in flight the jump controller owns the robot and needs no LQR, and damping the hips
            in the air would land the robot on limp legs: the jump lands first, and the step of
            the touchdown, which would hand the wheels back to the LQR, is the safe stop (the
            touchdown is about 420 steps after the fault)
        standing up: safe
      why: >
        the LQR owns the wheels while balancing and takes the robot back after a stand-up; its
        proposal missing at the wall bound marks it stale, and a stale owner, or the one a
        stand-up would hand the robot to, is a safe stop at once.
    - name: supervisor
      safe_within_steps: 20
      expect: {balancing: safe, jump flight: safe, standing up: safe}
      why: >
        nothing but the supervisor writes actuator_command; without it the drivers' command
        watchdog (hardware/config/hardware.yaml, command_timeout_ms 20) holds the last command
        until it is 20 ms old and then zeroes the wheel torque and damps the hips.
    - name: jump
      safe_within_steps: 10
      expect: {balancing: unchanged, jump flight: safe, standing up: unchanged}
      why: >
        while balancing or standing up it owns nothing: it is marked stale and balancing goes on
        unchanged; in flight it owns the hips, and losing the owner is a safe stop.
    - name: recovery
      safe_within_steps: 10
      expect: {balancing: unchanged, jump flight: unchanged, standing up: safe}
      why: >
        it owns the robot only while standing up (a safe stop then); otherwise it is marked
        stale and nothing changes.
    - name: recorder
      expect: {balancing: unchanged, jump flight: unchanged, standing up: unchanged}
      why: >
        nothing waits for the recorder: the loop goes on exactly as without it (its recording
        ends where it died).
