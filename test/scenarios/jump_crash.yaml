# The jump controller's process dies while the robot balances: balancing goes on.
scenario:
  name: jump_crash
  description: >
    On the fully split deployment the jump controller's process is killed (SIGKILL) before the
    step at 1.5 s of sim time while the robot balances (the simulator stops itself before that
    step, so the kill lands there in every run). The supervisor waits for the jump proposal of
    every step (sim.yaml), so that step closes after its wall-clock bound with the jump
    controller stale; it owned nothing, so there is no safety trip: the LQR keeps balancing and
    the jump controller is not waited for any more.
  deployment: split
  world: flat
  initial_state: standing
  seed: 84
  duration_s: 3.5
  events:
    - {t: 1.5, kill: jump}
  operator:
    timeline:
      - {t: 0.0, enable: true}
  criteria:
    - name: balancing throughout
      why: a controller that owns nothing may die without the robot noticing it
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: never a safe stop
      why: no owner lost, no limit crossed
      mode: safe_stop
      when: never
    - name: tilt stays under 3 deg
      why: as balance_mid, standstill on a flat floor with sensor noise only
      signal: theta_deg
      reduce: max_abs
      from_s: 0.5
      below: 3
    - name: body never touches
      why: only the wheels may touch the floor
      signal: body_contact
      reduce: max
      below: 0.5
