# The stick hit of paper V-A (Fig. 7): an impulsive push at the top of the body, rejected.
scenario:
  name: stick_hit
  description: >
    A hit of ${impulse} N s forward at the top of the body (0.11 m above the hip axis, the box's
    top face) while balancing at 0.45 m. A wooden stick swung by hand at a 10 kg robot gives
    a few N s; ${impulse} N s changes the body's momentum by about 0.3 m/s. The LQR must catch the
    tilt and bring the robot back to rest, like the paper's theta_dot and wheel torque graphs.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 7
  duration_s: 5
  variables: {impulse: 3.0}
  operator:
    timeline:
      - {t: 0.0, enable: true}
  disturbances:
    - {kind: impulse, start_s: 1.0, vector: [${impulse}, 0, 0], point_body_m: [0.0, 0.0, 0.11]}
  plots: [stick_hit]
  criteria:
    - name: tilt stays under 15 deg
      why: the paper's robot recovers without large excursions; 15 deg is well inside the 0.7 rad safety limit
      signal: theta_deg
      reduce: max_abs
      from_s: 1.0
      below: 15
    - name: velocity back under 0.05 m/s
      why: rejected means back at rest; the paper's torques settle within about 2 s, 3 s allowed
      signal: v
      reduce: settle_time
      threshold: 0.05
      from_s: 1.0
      below: 3.0
    - name: balancing throughout
      why: a rejected disturbance never leaves the balancing mode (no safe stop, no fall)
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: body never touches
      why: only the wheels may touch the floor
      signal: body_contact
      reduce: max
      below: 0.5
  envelope:
    variable: impulse
    low: 1.0
    high: 12.0
    passes: low
    resolution: 0.25
    figure: the largest stick impulse at the top of the body the robot rejects [N s]
