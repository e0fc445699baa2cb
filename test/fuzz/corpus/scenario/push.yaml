# A sustained push (paper V-A: "pushing, pulling or adding weight").
scenario:
  name: push
  description: >
    A steady force of 20 N forward at the top of the body for 2 s, as a hand leaning on the robot,
    then released. 20 N is about a fifth of the robot's weight: the LQR must lean into it (about
    20 deg), stop giving way while it still acts (its integral action), and come back to rest
    after release.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 11
  duration_s: 6
  operator:
    timeline:
      - {t: 0.0, enable: true}
  disturbances:
    - {kind: force, start_s: 1.0, duration_s: 2.0, vector: [20, 0, 0], point_body_m: [0.0, 0.0, 0.11]}
  plots: [stick_hit]
  criteria:
    - name: tilt stays under 28 deg
      why: >
        holding 20 N takes a lean of 20.2 deg: whole-robot moment balance about the wheel contact
        at h 0.45 m, M g l sin(lean) = F z_F, with body and legs M 8.8 kg at l 0.356 m above the
        axle and the force z_F = 0.10 + 0.46 cos(lean) m above the floor. A 15 deg lean holds only
        14.6 N; the other 5.4 N for 2 s would have to go into momentum, at least 1.4 m/s, more than
        the 1 m/s allowed below. Stopping the give-way at up to 1 m/s^2 leans 7.9 deg more (the
        LQR's acceleration feed-forward at 0.45 m): 28 deg, well inside the 0.7 rad safety limit
      signal: theta_deg
      reduce: max_abs
      from_s: 1.0
      below: 28
    - name: gives way slower than 1 m/s
      why: a robot that balances against a hand yields at walking pace at most
      signal: v
      reduce: max_abs
      from_s: 1.0
      below: 1.0
    - name: holds the push
      why: >
        a controller that resists has stopped giving way by the end of the push (its last 0.1 s:
        under a tenth of the bound above); without integral action the LQR reaches the lean only
        by rolling away, still at 2.4 m/s when the force ends
      signal: v
      reduce: max_abs
      from_s: 2.9
      to_s: 3.0
      below: 0.1
    - name: velocity back under 0.05 m/s
      why: after the release at 3 s the robot must come back to rest within 3 s
      signal: v
      reduce: settle_time
      threshold: 0.05
      from_s: 3.0
      below: 3.0
    - name: balancing throughout
      why: a sustained push is a disturbance to reject, not a reason for a safe stop
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: body never touches
      why: only the wheels may touch the floor
      signal: body_contact
      reduce: max
      below: 0.5
