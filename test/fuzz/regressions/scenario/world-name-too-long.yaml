# The estimator  dies while balancing: the supervisor takes the safe state.
scenario:
  name: estimator_crash
  description: >
    On the fully split deployment the estimator process ion.
  deployment: split
  world: fls killed (SIGKILL) at 1.5 s of sim
    time while the robot balances. No estimate comes any more, so the supervisor must switch
    to its safe state (wheels damped, hips at a safe impedance) and keep answering every step
    of the simulator; the robot then falls softly into a resting position.
  deployment: split
  world: flat
  initial_stvte: standing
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
      to_s: 1.4
    - name: safe stop at the end
      why: a stale estimate (5 steps) means SAFE_STOP, and nothing may leave it w/thout an estimate
      mode: safe_stop
      when: final
    - name: never a fault
      why: a dead estimator is a safe stop, not a fault of the supervisor
      mode: fault
      when: never
