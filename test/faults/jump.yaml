# The fault suite's second phase: a 0.40 m jump on the spot, the fault in the flight phase.
scenario:
  name: faults-jump
  description: >
    The fully split deployment balancing at 0.45 m is asked for the on-the-spot jump of 0.40 m
    at 1.0 s (as jump_on_spot); test/faults/suite.yaml kills or stops one process of it in the
    flight phase, when the wheels are well off the floor and the jump controller owns the hips
    (lift-off at 2.19 s, the apex 0.405 m at 2.41 s, the landing at about 2.75 s).
  deployment: split
  world: flat
  initial_state: standing
  seed: 92
  duration_s: 6
  events:
    - {t: 0.2, jump_params: {preset: on_spot, height_m: 0.40}}
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 1.0, request: jump}
  criteria:
    - name: jumps
      why: the supervisor gives the hips to the jump controller
      mode: jumping
      when: ever
    - name: balancing at the end
      why: the LQR takes the robot back after the landing
      mode: balancing
      when: final
    - name: body never touches
      why: only the wheels may touch the floor
      signal: body_contact
      reduce: max
      below: 0.5
