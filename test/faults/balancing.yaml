# The fault suite's first phase: the split deployment balancing at standstill.
scenario:
  name: faults-balancing
  description: >
    The fully split deployment (one process per component) balancing at 0.45 m on a flat floor;
    test/faults/suite.yaml kills or stops one process of it before the step at 1.5 s. Run as it
    is, the suite's reference: its state hash is what an unchanged trajectory must repeat.
  deployment: split
  world: flat
  initial_state: standing
  seed: 91
  duration_s: 5
  operator:
    timeline:
      - {t: 0.0, enable: true}
  criteria:
    - name: balancing throughout
      why: the healthy phase the faults are injected into
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: tilt stays under 3 deg
      why: as balance_mid, standstill on a flat floor with sensor noise only
      signal: theta_deg
      reduce: max_abs
      from_s: 0.5
      below: 3
