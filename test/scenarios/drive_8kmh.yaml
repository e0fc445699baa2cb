# Driving at the paper's top speed, 8 km/h (Table II), and stopping again.
scenario:
  name: drive_8kmh
  description: >
    From rest the operator asks for 2.2 m/s (7.9 km/h: the supervisor's v_max_m_s, the paper's
    8 km/h) for 4 s, then for 0. The supervisor ramps the reference at 1.5 m/s^2, so the robot
    is at speed by about 3 s and stops about 1.5 s after the command drops.
  deployment: composed
  world: flat
  initial_state: standing
  seed: 21
  duration_s: 8
  operator:
    timeline:
      - {t: 0.0, enable: true}
      - {t: 0.5, v: 2.2}
      - {t: 4.5, v: 0.0}
  criteria:
    - name: reaches 2.1 m/s
      why: within 5 % of the commanded 2.2 m/s once the ramp is over
      signal: v
      reduce: min
      from_s: 3.2
      to_s: 4.5
      above: 2.1
    - name: no faster than 2.4 m/s
      why: an overshoot of more than 10 % would mean the speed limit does not hold
      signal: v
      reduce: max
      below: 2.4
    - name: stopped within 3 s
      why: the ramp down takes 1.5 s; 3 s leaves the LQR time to settle
      signal: v
      reduce: settle_time
      threshold: 0.05
      from_s: 4.5
      below: 3.0
    - name: tilt stays under 15 deg
      why: 1.5 m/s^2 needs about 9 deg of lean; 15 deg leaves room for the transients
      signal: theta_deg
      reduce: max_abs
      below: 15
    - name: drove at least 6 m
      why: 4 s at up to 2.2 m/s with the ramps is about 7 m
      signal: x
      reduce: final
      above: 6.0
    - name: balancing throughout
      why: driving is balancing with a velocity reference
      mode: balancing
      when: throughout
      from_s: 0.5
    - name: body never touches
      why: only the wheels may touch the floor
      signal: body_contact
      reduce: max
      below: 0.5
