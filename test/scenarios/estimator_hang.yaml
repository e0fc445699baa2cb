# The estimator's process hangs (SIGSTOP) for longer than the supervisor's wall bound.
scenario:
  name: estimator_hang
  description: >
    On the fully split deployment the estimator process is stopped (SIGSTOP) before the step at
    1.5 s of sim time, to be continued 3 s of wall time later. After 2 s without its heartbeat
    the launcher kills it as a silent node (not fatal here); the step at 1.5 s never gets an
    estimate, so when the supervisor's wall bound in lockstep (fusion.lockstep_timeout_s, 2 s)
    runs out it answers that step with the safe command, and every later tick at once. Which of
    the two comes first does not matter: the robot falls softly from the same step.
  deployment: split
  world: flat
  initial_state: standing
  seed: 86
  duration_s: 3.5
  events:
    - {t: 1.5, stop: estimator, for_s: 3}
  operator:
    timeline:
      - {t: 0.0, enable: true}
  criteria:
    - name: balancing before the hang
      why: the hang happens to a healthy robot
      mode: balancing
      when: throughout
      from_s: 0.5
      to_s: 1.499
    - name: safe from the step of the hang
      why: >
        the step at 1.5 s got no estimate within the wall bound: it is answered with the safe
        command, well within the 10 ms of sim time the reliability issue asks
      mode: safe_stop
      when: throughout
      from_s: 1.501
    - name: every command safe from the step of the hang
      why: the step without an estimate is answered with nothing driven, and every later one
      signal: command_safe
      reduce: min
      from_s: 1.5
      at_least: 1
    - name: never a fault
      why: a hung estimator is a safe stop, not a fault of the supervisor
      mode: fault
      when: never
