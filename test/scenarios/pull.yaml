# A sustained pull (paper V-A: "pushing, pulling or adding weight").
scenario:
  name: pull
  description: >
    A steady force of 20 N backward at the top of the body for 2 s, as a hand leaning on the robot,
    then released. 20 N is about a fifth of the robot's weight: the LQR must lean into it and
    give way at a bounded speed (the state has no position), and come back to rest after release.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 11
  duration_s: 6
  operator:
    timeline:
      - {t: 0.0, enable: true}
  disturbances:
    - {kind: force, start_s: 1.0, duration_s: 2.0, vector: [-20, 0, 0], point_body_m: [0.0, 0.0, 0.11]}
  plots: [stick_hit]
  criteria:
    - name: tilt stays under 15 deg
      why: leaning into 20 N needs a few degrees; 15 deg is well inside the 0.7 rad safety limit
      signal: theta_deg
      reduce: max_abs
      from_s: 1.0
      below: 15
    - name: gives way slower than 1 m/s
      why: a robot that balances against a hand yields at walking pace at most
      signal: v
      reduce: max_abs
      from_s: 1.0
      below: 1.0
    - name: velocity back under 0.05 m/s
      why: after the release at 3 s the robot must come back to rest within 3 s
      signal: v
      reduce: settle_time
      threshold: 0.05
      from_s: 3.0
      below: 3.0
    - name: balancing throughout
      why: a sustained pull is a disturbance to reject, not a reason for a safe stop
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: body never touches
      why: only the wheels may touch the floor
      signal: body_contact
      reduce: max
      below: 0.5
