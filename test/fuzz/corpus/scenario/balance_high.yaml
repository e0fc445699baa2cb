# Balance at standstill at the top of the leg heights, 0.66 m (paper V-A; Table II: 0.31-0.66 m).
scenario:
  name: balance_high
  description: >
    The robot starts upright at a leg height of 0.62 m (initial state standing_high); the
    operator enables it and asks for 0.66 m, the upper end of the legs' range, and nothing else.
    The LQR must hold it still there.
  deployment: composed
  world: flat
  initial_state: standing_high
  seed: 101
  duration_s: 3
  operator:
    initial_h_m: 0.66
    timeline:
      - {t: 0.0, enable: true}
  plots: [stick_hit]
  criteria:
    - name: balancing from the start
      why: the supervisor hands over to the LQR once upright and enabled, and nothing makes it leave
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: tilt stays under 3 deg
      why: >
        standstill on a flat floor with sensor noise only; 3 deg is a tenth of the 0.7 rad
        safety limit and well above what noise and gyro bias alone should give
      signal: theta_deg
      reduce: max_abs
      from_s: 0.5
      below: 3
    - name: no drift in velocity
      why: a balanced robot at rest creeps at most a few cm/s while the estimator's bias settles
      signal: v
      reduce: max_abs
      from_s: 1.0
      below: 0.05
    - name: stays within 0.1 m
      why: the LQR's integral action (integral of v - v_ref) holds the robot where it stood
      signal: x
      reduce: max_abs
      below: 0.1
    - name: keeps its height
      precision: true
      why: the height controller holds the commanded 0.66 m within 1.5 cm, every sample after 1 s
      signal: h
      reduce: min
      from_s: 1.0
      at_least: 0.645
    - name: and no higher
      precision: true
      why: within 1.5 cm from above too
      signal: h
      reduce: max
      from_s: 1.0
      at_most: 0.675
    - name: body never touches
      why: only the wheels may touch the floor
      signal: body_contact
      reduce: max
      below: 0.5
