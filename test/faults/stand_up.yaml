# The fault suite's third phase: standing up from the sitting position.
scenario:
  name: faults-stand-up
  description: >
    The fully split deployment with the robot in the sitting resting position is asked to stand
    up at 2.0 s (as stand_up_sitting); test/faults/suite.yaml kills or stops one process of it
    while the recovery controller drives the body up.
  deployment: split
  world: flat
  initial_state: sitting
  seed: 93
  duration_s: 6.5
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 2.0, request: stand_up}
  criteria:
    - name: stands up
      why: the supervisor hands the robot to the recovery controller
      mode: standing_up
      when: ever
    - name: balancing at the end
      why: the stand-up ends with the LQR holding the robot upright
      mode: balancing
      when: final
