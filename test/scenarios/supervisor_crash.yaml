# The supervisor process dies while balancing: the drivers' own watchdog makes the drives safe.
scenario:
  name: supervisor_crash
  description: >
    On the fully split deployment the supervisor, the only writer of actuator_command, is
    killed (SIGKILL) before the step at 1.5 s of sim time while the robot balances. Nothing in
    the stack can command the drives any more: the drivers' command watchdog
    (hardware/config/hardware.yaml, command_timeout_ms 20) holds the last command until it is
    20 ms old, then zeroes the wheel torque and damps the hips. The simulator models exactly
    that once the step has gone unanswered for its wall bound (the runner sets
    simulator.lockstep.missing_command: drivers_watchdog for a supervisor it kills), and steps
    on: the robot falls softly in front of or behind its wheels and rests there.
  deployment: split
  world: flat
  initial_state: standing
  seed: 87
  duration_s: 3.5
  events:
    - {t: 1.5, kill: supervisor}
  operator:
    timeline:
      - {t: 0.0, enable: true}
  criteria:
    - name: balancing before the crash
      why: the crash happens to a healthy robot
      mode: balancing
      when: throughout
      from_s: 0.5
      to_s: 1.499
    - name: drives safe within the drivers' watchdog
      why: >
        the last command answered the step at 1.499 s; the watchdog trips once it is more than
        20 ms old, at 1.520 s; from then on the drives execute zero wheel torque and damped hips
        (hazard table: for a dead supervisor, within the drivers' own watchdog)
      signal: drives_safe
      reduce: min
      from_s: 1.520
      at_least: 1
    - name: no uncontrolled motion
      why: >
        with the wheel torque zero the robot cannot drive off: the axle travels no more than
        the fall itself rolls it, which is bounded by the height the body falls from (0.45 m
        at this height; measured 0.415 m, most of it the free wheels rolling back as the body
        tips over); the fault suite's max_travel_m
      signal: distance
      reduce: delta
      from_s: 1.5
      below: 0.5
    - name: at rest at the end
      why: a fallen robot with damped joints and unpowered wheels comes to rest
      signal: v
      reduce: max_abs
      from_s: 3.2
      below: 0.05
