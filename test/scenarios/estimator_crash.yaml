# The estimator process dies while balancing: the supervisor takes the safe state.
scenario:
  name: estimator_crash
  description: >
    On the fully split deployment the estimator process is killed (SIGKILL) at 1.5 s of sim
    time while the robot balances: the simulator stops itself before that step and the runner
    kills, so the kill lands between the same two steps in every run. No estimate comes any more, so the supervisor must switch
    to its safe state (wheels damped, hips at a safe impedance) and keep answering every step
    of the simulator; the robot then falls softly into a resting position.
  deployment: split
  world: flat
  initial_state: standing
  seed: 81
  duration_s: 3.5
  events:
    - {t: 1.5, kill: estimator}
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
    - name: safe within 10 ms of the kill
      why: >
        the step at 1.5 s gets no estimate; once the supervisor's wall bound on the open step
        runs out (lockstep: fusion.lockstep_timeout_s) it answers that step with the safe
        command, and every later one at once (measured: safe from 1.500 s; on the robot the
        bound is 20 ms and the fifth tick without an estimate, estimate_stale_steps, trips it);
        10 ms is the bound of the reliability issue (actuators safe within 10 ms of sim time of
        a fault being detectable)
      mode: safe_stop
      when: throughout
      from_s: 1.51
    - name: safe stop at the end
      why: a stale estimate (5 steps) means SAFE_STOP, and nothing may leave it without an estimate
      mode: safe_stop
      when: final
    - name: every command safe from the step of the kill
      why: >
        the actuator state itself, beside the mode: from the step without an estimate on,
        nothing is driven (wheels at zero torque, hips damped)
      signal: command_safe
      reduce: min
      from_s: 1.5
      at_least: 1
    - name: never a fault
      why: a dead estimator is a safe stop, not a fault of the supervisor
      mode: fault
      when: never
