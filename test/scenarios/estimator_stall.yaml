# The estimator's process stalls (SIGSTOP) for half a second of wall time while balancing.
scenario:
  name: estimator_stall
  description: >
    On the fully split deployment the estimator process is stopped (SIGSTOP) before the step at
    1.5 s of sim time and continued (SIGCONT) 0.5 s of wall time later, as a loaded machine or a
    debugger stalls a process. In lockstep that is a pause, not a fault: the simulator waits
    for the step's command, the supervisor waits for the step's estimate (its wall bound is
    2 s), and the run goes on exactly as without the stall (fault_stall_test compares the
    state hashes).
  deployment: split
  world: flat
  initial_state: standing
  seed: 85
  duration_s: 3
  events:
    - {t: 1.5, stop: estimator, for_s: 0.5}
  operator:
    timeline:
      - {t: 0.0, enable: true}
  criteria:
    - name: balancing throughout
      why: a stall shorter than the supervisor's wall bound is no fault in lockstep
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: never a safe stop
      why: no step went without its estimate
      mode: safe_stop
      when: never
    - name: tilt stays under 3 deg
      why: as balance_mid, standstill on a flat floor with sensor noise only
      signal: theta_deg
      reduce: max_abs
      from_s: 0.5
      below: 3
