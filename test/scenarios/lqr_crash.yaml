# The LQR process dies while balancing: the supervisor takes the safe state at that step.
scenario:
  name: lqr_crash
  description: >
    On the fully split deployment the LQR process is killed (SIGKILL) before the step at 1.5 s
    of sim time while the robot balances (the simulator stops itself before that step, so the
    kill lands there in every run). The estimate of that step comes, the LQR's proposal never
    does: the supervisor, which waits for the LQR in every step, gives up after its wall-clock
    bound and answers that same step with the safe command (the proposal is stale), then every
    later step at once; the robot falls softly into a resting position.
  deployment: split
  world: flat
  initial_state: standing
  seed: 83
  duration_s: 3.5
  events:
    - {t: 1.5, kill: lqr}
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
    - name: safe from the step of the kill
      why: >
        the balancing controller's proposal is missing for the 1.5 s step: that step is answered
        with the safe command (robot_mode says so from 1.5 s on), well within the 10 ms the
        reliability issue asks
      mode: safe_stop
      when: throughout
      from_s: 1.501
    - name: safe stop at the end
      why: nothing may leave the safe stop without the LQR
      mode: safe_stop
      when: final
    - name: every command safe from the step of the kill
      why: the step whose LQR proposal is missing is already answered with nothing driven
      signal: command_safe
      reduce: min
      from_s: 1.5
      at_least: 1
    - name: never a fault
      why: a dead controller is a safe stop, not a fault of the supervisor
      mode: fault
      when: never
